# capture: the one capture pipeline graspd and graspctl both run (docs/capture-pipeline.md): the device manager
# over the drivers' device contract, the fusion policy, the live pipeline (fusion -> live matcher) and the
# recording host.
graspd_library(capture
  SOURCES capture.cpp device_config.cpp device_manager.cpp device_manager_log.cpp device_manager_lookup.cpp
          pipeline.cpp recording_host.cpp request_files.cpp request_limits.cpp session_plan.cpp sink.cpp
          thread_name.cpp
  DEPS graspd::core graspd::protocol graspd::transport graspd::cyberglove graspd::gypsy graspd::fusion
       graspd::matcher graspd::recorder spdlog::spdlog fmt::fmt)
