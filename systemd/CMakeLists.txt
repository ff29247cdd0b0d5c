# systemd units (graspd.service, graspd.socket) and the sysusers.d entry for the graspd account.
# systemd reads /usr/lib/systemd/system (packages) and /etc/systemd/system (site), never <prefix>/lib/systemd.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(GRASPD_SYSTEMD_UNIT_DIR_DEFAULT "/usr/lib/systemd/system")
  set(GRASPD_SYSUSERS_DIR_DEFAULT "/usr/lib/sysusers.d")
else()
  set(GRASPD_SYSTEMD_UNIT_DIR_DEFAULT "/etc/systemd/system")
  set(GRASPD_SYSUSERS_DIR_DEFAULT "/etc/sysusers.d")
endif()
set(GRASPD_SYSTEMD_UNIT_DIR "${GRASPD_SYSTEMD_UNIT_DIR_DEFAULT}" CACHE PATH "Where graspd.service/.socket go")
set(GRASPD_SYSUSERS_DIR "${GRASPD_SYSUSERS_DIR_DEFAULT}" CACHE PATH "Where sysusers.d/graspd.conf goes")

# The build tree's copy (checked by the tests) names the configured prefix; the installed copy is filled again at
# install time, so `cmake --install BUILD --prefix P` gives a unit whose ExecStart is P's graspd.
set(GRASPD_SBINDIR ${CMAKE_INSTALL_FULL_SBINDIR})
set(GRASPD_DOCDIR ${CMAKE_INSTALL_FULL_DOCDIR})
configure_file(graspd.service.in ${CMAKE_CURRENT_BINARY_DIR}/graspd.service @ONLY)
set(GRASPD_INSTALLED_UNIT ${CMAKE_CURRENT_BINARY_DIR}/installed/graspd.service)
install(CODE "
  set(GRASPD_SBINDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_SBINDIR}\")
  set(GRASPD_DOCDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DOCDIR}\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/graspd.service.in\" \"${GRASPD_INSTALLED_UNIT}\" @ONLY)
" COMPONENT daemon)
install(FILES ${GRASPD_INSTALLED_UNIT} graspd.socket DESTINATION ${GRASPD_SYSTEMD_UNIT_DIR} COMPONENT daemon)
install(FILES graspd.sysusers.conf DESTINATION ${GRASPD_SYSUSERS_DIR} RENAME graspd.conf COMPONENT daemon)
