# Google Benchmark target (docs/performance.md): not part of ctest; run it with scripts/bench.sh.
# The benchmarks read the default case of this source tree.
add_compile_definitions(VDWSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(bench_rhs bench_rhs.cpp)
target_link_libraries(bench_rhs PRIVATE vdwsph_lib vdwsph_engine_internal benchmark::benchmark)
target_compile_options(bench_rhs PRIVATE ${VDWSPH_WARNINGS})

# Fixed-work driver for callgrind instruction counts (scripts/bench.sh --callgrind).
add_executable(profile_rhs profile_rhs.cpp)
target_link_libraries(profile_rhs PRIVATE vdwsph_lib vdwsph_engine_internal)
target_compile_options(profile_rhs PRIVATE ${VDWSPH_WARNINGS})

# The state vector's operations against SUNDIALS' own (docs/performance.md, "CVODE's vector
# operations").
add_executable(bench_vector bench_vector.cpp)
target_link_libraries(bench_vector PRIVATE vdwsph_lib benchmark::benchmark)
target_compile_options(bench_vector PRIVATE ${VDWSPH_WARNINGS})

# The cost-per-particle ratio of N = 57,600 against 900 in alternating blocks, for a machine whose
# speed drifts (docs/performance.md, "Targets").
add_executable(scaling_ratio scaling_ratio.cpp)
target_link_libraries(scaling_ratio PRIVATE vdwsph_lib vdwsph_engine_internal)
target_compile_options(scaling_ratio PRIVATE ${VDWSPH_WARNINGS})

# The cost of an OpenMP region around a per-particle loop (docs/performance.md, "Parallel
# regions").
add_executable(bench_parallel bench_parallel.cpp)
target_link_libraries(bench_parallel PRIVATE vdwsph_lib benchmark::benchmark)
target_compile_options(bench_parallel PRIVATE ${VDWSPH_WARNINGS})

# The part of each sweep's time that is memory at large N: chunks timed inside a whole sweep
# against the same chunks repeated in cache (docs/performance.md, "Where the large-N cost is").
add_executable(cache_penalty cache_penalty.cpp)
target_link_libraries(cache_penalty PRIVATE vdwsph_lib vdwsph_engine_internal)
target_compile_options(cache_penalty PRIVATE ${VDWSPH_WARNINGS})

# SHA-256 of ydot and the fields for fixed scenes, to compare two commits bit for bit.
add_executable(ydot_digest ydot_digest.cpp)
target_link_libraries(ydot_digest PRIVATE vdwsph_lib)
target_compile_options(ydot_digest PRIVATE ${VDWSPH_WARNINGS})
