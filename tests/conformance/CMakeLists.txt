# The shared conformance check of graspctl's command-line contracts, run from outside the project.
set(GRASPD_CONFORMANCE ${PROJECT_SOURCE_DIR}/../shared/conformance/conformance.py CACHE FILEPATH
    "conformance.py from the shared folder")
if(EXISTS ${GRASPD_CONFORMANCE})
  foreach(part cyberglove gypsy matcher)
    add_test(NAME conformance.${part}
             COMMAND /usr/bin/python3 ${GRASPD_CONFORMANCE} $<TARGET_FILE:graspctl> ${part})
    set_tests_properties(conformance.${part} PROPERTIES TIMEOUT 120 LABELS conformance)
  endforeach()
else()
  message(WARNING "conformance.py not found at ${GRASPD_CONFORMANCE}: the conformance tests are not registered")
endif()
