# graspctl: one subcommand family per file (cmd_*.cpp); main.cpp wires them together.
set(GRASPCTL_SOURCES
  cmd_cyberglove.cpp cmd_daemon.cpp cmd_fusion.cpp cmd_fusion_calibrate.cpp cmd_fusion_live.cpp cmd_gypsy.cpp
  cmd_import.cpp cmd_matcher.cpp cmd_recorder.cpp cmd_session.cpp cmd_sim.cpp cyberglove_capture.cpp
  cyberglove_emulate.cpp cyberglove_live.cpp cyberglove_monitor.cpp gypsy_emulate.cpp main.cpp matcher_clips.cpp
  matcher_eval.cpp matcher_eval_clips.cpp matcher_eval_report.cpp matcher_eval_trials.cpp matcher_info.cpp
  matcher_takes.cpp recorder_clip.cpp recorder_export.cpp recorder_load.cpp recorder_plot.cpp recorder_replay.cpp
  recorder_replay_player.cpp recorder_replay_print.cpp recorder_replay_serve.cpp session_live.cpp session_prompt.cpp
  session_remote.cpp session_status.cpp)
set(GRASPCTL_DEPS graspd::core graspd::transport graspd::cyberglove graspd::gypsy graspd::sim graspd::fusion
  graspd::matcher graspd::importers graspd::recorder graspd::protocol graspd::capture graspd::daemon CLI11::CLI11
  nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
graspd_executable(graspctl SOURCES ${GRASPCTL_SOURCES} DEPS ${GRASPCTL_DEPS})
install(TARGETS graspctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
