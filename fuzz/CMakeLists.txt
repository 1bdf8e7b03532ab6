# libFuzzer targets (issue 6): design-file loading and CSV log parsing. Clang only; built by
# scripts/fuzz.sh into build/fuzz with -DMRAC_BUILD_FUZZ=ON (the library is instrumented there
# with -fsanitize=fuzzer-no-link,address,undefined through CMAKE_CXX_FLAGS). docs/reliability.md.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MRAC_BUILD_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14")
endif()
foreach(target fuzz_design fuzz_csv)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mrac::toolkit)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
