# Recorder unit tests: container, CRC32C, writer faults (injected and on a real 1 MiB tmpfs), recovery, manifest.
if(TARGET graspd_recorder)
  graspd_test(recorder_tests
    SOURCES crc32c_test.cpp clip_format_test.cpp clip_reader_test.cpp clip_writer_test.cpp clip_recover_test.cpp
            session_manifest_test.cpp disk_full_test.cpp clip_export_test.cpp clip_fixtures.cpp
    DEPS graspd::recorder)
endif()
