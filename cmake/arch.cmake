# Instruction set of the RHS engine (src/engine/): its pair loops run one SIMD lane per particle
# row (src/engine/simd.hpp), 8 lanes with AVX-512, 4 with AVX2 and 2 with the SSE2 baseline.
# "auto" builds for the widest of x86-64-v4 (AVX-512) and x86-64-v3 (AVX2 + FMA) that the compiler
# targets and this machine runs, else for the compiler's default; "none" keeps the default; any
# other value is passed to -march. The results are bitwise the same for every choice:
# -ffp-contract=off keeps a * b + c as two rounded operations in scalar and vector code.
# (valgrind stops on AVX-512: profile with x86-64-v3.)
#
# The -march goes to the engine's objects and to the internal tests and benchmarks that include
# engine headers (the interface target vdwsph_arch), not to the rest of the library, the driver or
# a consumer of the installed package: no installed header depends on it
# (tests/installed_headers.cmake).
set(VDWSPH_ARCH "auto" CACHE STRING "-march of the RHS engine: auto, none, or a -march value")
if(VDWSPH_ARCH STREQUAL "auto")
  include(CheckCXXSourceRuns)
  set(VDWSPH_MARCH "")
  # A fused multiply-add in the level's widest vectors: compiles and runs only where it is supported.
  foreach(level_bits IN ITEMS "v4;512;_mm512_reduce_add_pd(v) == 32.0"
                              "v3;256;_mm256_cvtsd_f64(v) == 4.0")
    list(GET level_bits 0 level)
    list(GET level_bits 1 bits)
    list(GET level_bits 2 check)
    set(CMAKE_REQUIRED_FLAGS "-march=x86-64-${level}")
    check_cxx_source_runs("
      #include <immintrin.h>
      int main() {
        volatile double a = 1.5;
        __m${bits}d v = _mm${bits}_fmadd_pd(_mm${bits}_set1_pd(a), _mm${bits}_set1_pd(2.0),
                                           _mm${bits}_set1_pd(1.0));
        return ${check} ? 0 : 1;
      }" VDWSPH_RUNS_X86_64_${level})
    unset(CMAKE_REQUIRED_FLAGS)
    if(VDWSPH_RUNS_X86_64_${level})
      set(VDWSPH_MARCH "x86-64-${level}")
      break()
    endif()
  endforeach()
elseif(VDWSPH_ARCH STREQUAL "none")
  set(VDWSPH_MARCH "")
else()
  set(VDWSPH_MARCH "${VDWSPH_ARCH}")
endif()
add_library(vdwsph_arch INTERFACE)
if(VDWSPH_MARCH)
  target_compile_options(vdwsph_arch INTERFACE -march=${VDWSPH_MARCH})
endif()
add_compile_options(-ffp-contract=off)
message(STATUS "vdwsph: engine -march=${VDWSPH_MARCH} (VDWSPH_ARCH=${VDWSPH_ARCH}), -ffp-contract=off")
