# libFuzzer targets (configure with clang and -DGRASPD_FUZZ=ON). Each folder holds one target (fuzz_<name>) and
# its seed corpus in corpus/; graspd_fuzz_target() adds the target to `fuzz_targets` for scripts/fuzz.sh.
if(GRASPD_FUZZ)
  add_custom_target(fuzz_targets)
  function(graspd_fuzz_target name)
    cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE ${ARG_DEPS})
    add_dependencies(fuzz_targets ${name})
  endfunction()
  graspd_subdirectories(candump capture clip control cyberglove framing gypsy importers subject tags)
endif()
