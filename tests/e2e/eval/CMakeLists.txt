# End to end: `graspctl eval` on a small slice of the bundled sessions (data/sessions.tar.gz, unpacked by the test),
# and `tree build` / `eval` on session folders made from it (redo takes, two objects, a copied folder); the real
# dfki-pillow take imported, built and evaluated (real_take_e2e_test.cpp).
graspd_test(eval_e2e_tests SOURCES eval_e2e_test.cpp DEPS graspd::core nlohmann_json::nlohmann_json TIMEOUT 120)
target_compile_definitions(eval_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(eval_e2e_tests graspctl)
graspd_test(takes_e2e_tests SOURCES takes_e2e_test.cpp DEPS graspd::recorder graspd::core nlohmann_json::nlohmann_json
            TIMEOUT 120)
target_compile_definitions(takes_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(takes_e2e_tests graspctl)
graspd_test(real_take_e2e_tests SOURCES real_take_e2e_test.cpp DEPS graspd::core nlohmann_json::nlohmann_json TIMEOUT 120)
target_compile_definitions(real_take_e2e_tests PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
add_dependencies(real_take_e2e_tests graspctl)
