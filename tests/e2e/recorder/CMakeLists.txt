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
  DEPS graspd::recorder TIMEOUT 120)
target_compile_definitions(recorder_e2e_tests PRIVATE
  RECORDER_CRASH_WRITER="$<TARGET_FILE:recorder_crash_writer>")
add_dependencies(recorder_e2e_tests recorder_crash_writer)
# Blender opens the BVH export (skips without Blender: the set-up does not install it).
add_test(NAME recorder.blender_bvh COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/blender_bvh.sh $<TARGET_FILE:graspctl>)
set_tests_properties(recorder.blender_bvh PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
