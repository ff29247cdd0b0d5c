# Recorder end-to-end: the `graspctl clip` command implementations on real files, and kill -9 of a recording
# process (a helper executable) then recover. The commands are linked in-process (tools/graspctl/recorder_*.cpp)
# so these tests build even while other areas' graspctl commands are half-written.
add_executable(recorder_crash_writer crash_writer.cpp ${PROJECT_SOURCE_DIR}/tests/unit/recorder/clip_fixtures.cpp)
target_compile_options(recorder_crash_writer PRIVATE ${GRASPD_WARNINGS})
target_link_libraries(recorder_crash_writer PRIVATE graspd::recorder)
set(RECORDER_CLI ${PROJECT_SOURCE_DIR}/tools/graspctl)
graspd_test(recorder_e2e_tests
  SOURCES kill_recover_test.cpp clip_cli_test.cpp ${PROJECT_SOURCE_DIR}/tests/unit/recorder/clip_fixtures.cpp
          ${RECORDER_CLI}/recorder_clip.cpp ${RECORDER_CLI}/recorder_export.cpp ${RECORDER_CLI}/recorder_plot.cpp ${RECORDER_CLI}/recorder_load.cpp
  DEPS graspd::recorder graspd::matcher TIMEOUT 120)
target_compile_definitions(recorder_e2e_tests PRIVATE
  RECORDER_CRASH_WRITER="$<TARGET_FILE:recorder_crash_writer>")
add_dependencies(recorder_e2e_tests recorder_crash_writer)
# Blender opens the BVH export (skips without Blender: the set-up does not install it).
add_test(NAME recorder.blender_bvh COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/blender_bvh.sh $<TARGET_FILE:graspctl>)
set_tests_properties(recorder.blender_bvh PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
# The clip format page as a specification: a second reader written from recorder/CLIP_FORMAT.md alone (Python,
# Debian's python3-protobuf, clip_pb2 generated here by protoc, its own CRC32C) must read what graspctl clip info,
# export and verify read, on bundled clips (data/sessions.tar.gz, sampled by the test) and damaged copies of them.
set(CLIP_PB2_DIR ${CMAKE_CURRENT_BINARY_DIR}/python)
set(CLIP_PB2 ${CLIP_PB2_DIR}/graspd/v1/clip_pb2.py)
add_custom_command(OUTPUT ${CLIP_PB2}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CLIP_PB2_DIR}
  COMMAND protobuf::protoc --python_out=${CLIP_PB2_DIR} -I ${PROJECT_SOURCE_DIR}/protocol
          ${PROJECT_SOURCE_DIR}/protocol/graspd/v1/clip.proto
  DEPENDS ${PROJECT_SOURCE_DIR}/protocol/graspd/v1/clip.proto
  COMMENT "protoc --python_out: clip_pb2.py for the clip format's second reader")
add_custom_target(clip_spec_pb2 ALL DEPENDS ${CLIP_PB2})
add_test(NAME recorder.clip_spec
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/clip_spec/clip_spec_test.py --graspctl $<TARGET_FILE:graspctl>
          --pb2-dir ${CLIP_PB2_DIR} --sessions ${PROJECT_SOURCE_DIR}/data/sessions.tar.gz)
set_tests_properties(recorder.clip_spec PROPERTIES TIMEOUT 120)
# graspctl clip export --xdf read back by Debian's libxdf (libxdf-dev), a reader written outside this project.
find_package(libxdf REQUIRED)
graspd_test(recorder_xdf_tests
  SOURCES xdf_export_test.cpp
          ${RECORDER_CLI}/recorder_clip.cpp ${RECORDER_CLI}/recorder_export.cpp ${RECORDER_CLI}/recorder_plot.cpp ${RECORDER_CLI}/recorder_load.cpp
  DEPS graspd::recorder graspd::matcher XDF::xdf_shared TIMEOUT 60)
