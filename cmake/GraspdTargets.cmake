# Helpers that give every graspd target the same warnings, sanitizers and naming (graspd::<folder>).

set(GRASPD_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor)
if(GRASPD_WERROR)
  list(APPEND GRASPD_WARNINGS -Werror)
endif()

if(GRASPD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# graspd_library(<name> SOURCES ... [DEPS ...]): a static library graspd_<name> with ALIAS graspd::<name>.
function(graspd_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(graspd_${name} STATIC ${ARG_SOURCES})
  add_library(graspd::${name} ALIAS graspd_${name})
  target_include_directories(graspd_${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  target_compile_options(graspd_${name} PRIVATE ${GRASPD_WARNINGS})
  target_link_libraries(graspd_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(graspd_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# graspd_executable(<name> SOURCES ... [DEPS ...])
function(graspd_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${GRASPD_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
endfunction()

# graspd_test(<name> SOURCES ... [DEPS ...] [LABELS ...] [TIMEOUT s] [SERIAL]): a GoogleTest binary registered
# with ctest. SERIAL: its tests run alone (timing-sensitive end-to-end tests that measure real latencies).
function(graspd_test name)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${GRASPD_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE GRASPD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             GRASPD_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(props TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND props LABELS ${ARG_LABELS})
  endif()
  if(ARG_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

# add_subdirectory() for every child folder of the current source folder that has a CMakeLists.txt, so a new
# test area is picked up by creating it (tests/unit/<area>/, tests/e2e/<area>/, ...).
function(graspd_add_child_folders)
  file(GLOB children LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
  foreach(child ${children})
    if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()
