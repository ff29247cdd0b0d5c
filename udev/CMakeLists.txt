# udev rules: 99-graspd.rules filled from the template with the site's serial numbers (udev/README.md).
set(GRASPD_GLOVE_SERIAL "SET-GLOVE-SERIAL" CACHE STRING "CyberGlove III FTDI bridge serial number (udevadm info -a)")
set(GRASPD_EXO_SERIAL "SET-EXO-SERIAL" CACHE STRING "Exoskeleton USB-serial adapter serial number")
set(GRASPD_EXO_USB "0403:6001" CACHE STRING "Exoskeleton USB-serial adapter VID:PID, lower-case hex")
if(GRASPD_GLOVE_SERIAL STREQUAL "SET-GLOVE-SERIAL" OR GRASPD_EXO_SERIAL STREQUAL "SET-EXO-SERIAL")
  message(STATUS "udev: GRASPD_GLOVE_SERIAL / GRASPD_EXO_SERIAL not set: the installed rules match no device "
                 "until they are (see udev/README.md)")
endif()
set(GRASPD_UDEV_RULES ${CMAKE_CURRENT_BINARY_DIR}/99-graspd.rules)
add_custom_command(OUTPUT ${GRASPD_UDEV_RULES}
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fill-rules.sh --glove-serial ${GRASPD_GLOVE_SERIAL}
          --exo-serial ${GRASPD_EXO_SERIAL} --exo-usb ${GRASPD_EXO_USB}
          --template ${CMAKE_CURRENT_SOURCE_DIR}/99-graspd.rules.in --output ${GRASPD_UDEV_RULES}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/99-graspd.rules.in ${CMAKE_CURRENT_SOURCE_DIR}/fill-rules.sh
  COMMENT "udev: 99-graspd.rules for glove ${GRASPD_GLOVE_SERIAL}, exo ${GRASPD_EXO_USB} ${GRASPD_EXO_SERIAL}")
add_custom_target(graspd_udev_rules ALL DEPENDS ${GRASPD_UDEV_RULES})

# udev reads /usr/lib/udev/rules.d (packages) and /etc/udev/rules.d (site), never <prefix>/lib/udev.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(GRASPD_UDEV_RULES_DIR_DEFAULT "/usr/lib/udev/rules.d")
else()
  set(GRASPD_UDEV_RULES_DIR_DEFAULT "/etc/udev/rules.d")
endif()
set(GRASPD_UDEV_RULES_DIR "${GRASPD_UDEV_RULES_DIR_DEFAULT}" CACHE PATH "Where 99-graspd.rules is installed")
install(FILES ${GRASPD_UDEV_RULES} DESTINATION ${GRASPD_UDEV_RULES_DIR} COMPONENT daemon)
install(FILES 99-graspd.rules.in fill-rules.sh README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/graspd/udev COMPONENT daemon)
