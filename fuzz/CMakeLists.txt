# Fuzz targets (README: Guarantees). With FEATBENCH_FUZZ (clang only; the
# sanitizer build of scripts/sanitize.sh) they are libFuzzer binaries; in every
# build a replay driver runs their corpus as ctest regression tests.
foreach(target suite report)
  if(FEATBENCH_FUZZ)
    add_executable(fuzz_${target} fuzz_${target}.cpp)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${target} fuzz_${target}.cpp replay_main.cpp)
  endif()
  target_link_libraries(fuzz_${target} PRIVATE featbench_app)
  if(FEATBENCH_FUZZ)  # -runs=0: each corpus input once, then stop
    add_test(NAME fuzz_${target}_corpus COMMAND fuzz_${target} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  else()
    add_test(NAME fuzz_${target}_corpus COMMAND fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  endif()
endforeach()
