# Tests of what `cmake --install` puts on a machine: the udev rules and the systemd units, with the udev and
# systemd tools of this machine. Shell scripts; exit 77 means skipped (tool or mount namespace missing).
set(GRASPD_INSTALL_TESTS ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME install.udev_rules
  COMMAND sh ${GRASPD_INSTALL_TESTS}/check_udev_rules.sh ${PROJECT_BINARY_DIR}/udev/99-graspd.rules)
set_tests_properties(install.udev_rules PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60
  ENVIRONMENT "GRASPD_GLOVE_SERIAL=${GRASPD_GLOVE_SERIAL};GRASPD_EXO_SERIAL=${GRASPD_EXO_SERIAL};GRASPD_EXO_USB=${GRASPD_EXO_USB}")
add_test(NAME install.udev_rules_check_reports_mistakes
  COMMAND sh ${GRASPD_INSTALL_TESTS}/check_udev_rules.sh --expect-diagnostics ${GRASPD_INSTALL_TESTS}/broken.rules)
set_tests_properties(install.udev_rules_check_reports_mistakes PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
add_test(NAME install.udev_fill_rules_refuses_glob_serials
  COMMAND sh ${PROJECT_SOURCE_DIR}/udev/fill-rules.sh --glove-serial "FT*" --exo-serial A1)
set_tests_properties(install.udev_fill_rules_refuses_glob_serials PROPERTIES WILL_FAIL TRUE TIMEOUT 10)

add_test(NAME install.systemd_units
  COMMAND sh ${GRASPD_INSTALL_TESTS}/check_systemd_units.sh ${PROJECT_BINARY_DIR} ${CMAKE_INSTALL_FULL_SBINDIR}
          ${GRASPD_SYSTEMD_UNIT_DIR})
set_tests_properties(install.systemd_units PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
add_test(NAME install.systemd_verify_check_reports_mistakes
  COMMAND sh ${GRASPD_INSTALL_TESTS}/check_systemd_units.sh --expect-verify-output ${GRASPD_INSTALL_TESTS}/broken.service)
set_tests_properties(install.systemd_verify_check_reports_mistakes PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
