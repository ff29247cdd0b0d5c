# recorder: sessions, clips, recovery, replay and export. Depends on drivers (the codecs, for
# replaying a clip's raw bytes), fusion and protocol (docs/architecture.md).
graspd_library(recorder
  SOURCES clip_export.cpp clip_format.cpp clip_frame.cpp clip_object.cpp clip_plot.cpp clip_reader.cpp
          clip_recover.cpp clip_replay.cpp clip_replay_align.cpp clip_replay_capture.cpp clip_replay_clock.cpp
          clip_replay_compare.cpp clip_replay_devices.cpp clip_replay_fuse.cpp clip_replay_startup.cpp
          clip_replay_walk.cpp clip_writer.cpp crc32c.cpp file_sink.cpp motion_trigger.cpp session.cpp
          session_manifest.cpp session_plan.cpp session_status.cpp session_take.cpp startup_capture.cpp
          clip_xdf.cpp xdf_writer.cpp
  DEPS graspd::core graspd::transport graspd::cyberglove graspd::gypsy graspd::fusion graspd::protocol fmt::fmt
       nlohmann_json::nlohmann_json)
