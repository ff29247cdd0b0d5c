# Recorder unit tests: container, CRC32C, writer faults (injected and on a real 1 MiB tmpfs), recovery, manifest,
# sessions (plan, takes, device loss, disk full, resume), the motion trigger, and clip replay through the codecs.
graspd_test(recorder_tests SOURCES clip_export_test.cpp clip_format_test.cpp clip_frame_test.cpp clip_reader_test.cpp
  clip_recover_test.cpp clip_writer_test.cpp crc32c_test.cpp disk_full_test.cpp object_margin_test.cpp
  session_manifest_test.cpp startup_capture_test.cpp test_clip_replay.cpp test_clip_replay_clock.cpp
  test_clip_replay_pairing.cpp test_clip_replay_reconnect.cpp test_clip_replay_startup.cpp test_motion_trigger.cpp
  test_session.cpp test_session_failed_takes.cpp test_session_faults.cpp test_session_startup.cpp clip_fixtures.cpp
  replay_fixtures.cpp session_fixtures.cpp
  DEPS graspd::recorder graspd::cyberglove graspd::gypsy graspd::fusion graspd::transport graspd::core
  TIMEOUT 60)
