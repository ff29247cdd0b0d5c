# graspctl's public contracts (decode output of both devices, match answers, exit codes and error messages),
# checked by graspctl_contracts.py with byte streams and reference answers made from the docs alone.
foreach(part cyberglove gypsy matcher errors)
  add_test(NAME conformance.${part}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/graspctl_contracts.py $<TARGET_FILE:graspctl> ${part})
  set_tests_properties(conformance.${part} PROPERTIES TIMEOUT 120 LABELS conformance)
endforeach()

# An optional extra: a conformance script kept outside the project, run as `SCRIPT GRASPCTL PART`
# (-DGRASPD_EXTERNAL_CONFORMANCE=/path/to/conformance.py). Not set: nothing is registered and nothing is said.
set(GRASPD_EXTERNAL_CONFORMANCE "" CACHE FILEPATH "An outside conformance script to run as well (optional)")
if(GRASPD_EXTERNAL_CONFORMANCE)
  if(NOT EXISTS ${GRASPD_EXTERNAL_CONFORMANCE})
    message(FATAL_ERROR "GRASPD_EXTERNAL_CONFORMANCE: ${GRASPD_EXTERNAL_CONFORMANCE} does not exist")
  endif()
  foreach(part cyberglove gypsy matcher)
    add_test(NAME conformance.external.${part}
             COMMAND /usr/bin/python3 ${GRASPD_EXTERNAL_CONFORMANCE} $<TARGET_FILE:graspctl> ${part})
    set_tests_properties(conformance.external.${part} PROPERTIES TIMEOUT 120 LABELS conformance-external)
  endforeach()
endif()
