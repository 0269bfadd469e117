# libFuzzer target for vdw::parse_case (configure with -DVDWSPH_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++;
# docs/robustness.md). Built from the parser's own sources, not from vdwsph_lib, so that every
# object it runs is instrumented for coverage, ASan and UBSan; toml++ is compiled header-only
# into it for the same reason (the Debian libtomlplusplus.so is not instrumented).
set(VDWSPH_FUZZ_SECONDS 60 CACHE STRING "Seconds the ctest entry fuzz_case runs the fuzzer")

add_executable(fuzz_case fuzz_case.cpp
  ${PROJECT_SOURCE_DIR}/src/case.cpp
  ${PROJECT_SOURCE_DIR}/src/integrators/butcher_tables.cpp
  ${PROJECT_SOURCE_DIR}/src/integrators/integrator_names.cpp)
target_include_directories(fuzz_case PRIVATE ${PROJECT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(fuzz_case SYSTEM PRIVATE
  $<TARGET_PROPERTY:tomlplusplus::tomlplusplus,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(fuzz_case PRIVATE Eigen3::Eigen SUNDIALS::arkode SUNDIALS::nvecserial)
target_compile_definitions(fuzz_case PRIVATE TOML_HEADER_ONLY=1
  VDWSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set(VDWSPH_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer
  -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/ubsan_ignorelist.txt
  -include ${CMAKE_CURRENT_SOURCE_DIR}/toml_fuzz_config.hpp)
target_compile_options(fuzz_case PRIVATE ${VDWSPH_FUZZ_FLAGS} ${VDWSPH_WARNINGS})
target_link_options(fuzz_case PRIVATE -fsanitize=fuzzer,address,undefined)

# New inputs go to the build tree, never into the seed corpus in the source tree; crashes are
# written as fuzz-artifacts/crash-<sha1> (copy them to tests/fuzz/regressions/).
set(work ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
set(artifacts ${CMAKE_CURRENT_BINARY_DIR}/fuzz-artifacts)
file(MAKE_DIRECTORY ${work} ${artifacts})
add_test(NAME fuzz_case COMMAND fuzz_case
  -max_total_time=${VDWSPH_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 -max_len=8192
  -dict=${CMAKE_CURRENT_SOURCE_DIR}/case.dict -artifact_prefix=${artifacts}/
  ${work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
math(EXPR fuzz_timeout "${VDWSPH_FUZZ_SECONDS} + 120")
set_tests_properties(fuzz_case PROPERTIES LABELS fuzz TIMEOUT ${fuzz_timeout}
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
