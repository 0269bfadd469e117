cmake_minimum_required(VERSION 3.25)
project(vdwsph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VDWSPH_WERROR "Treat warnings as errors" OFF)
option(VDWSPH_BUILD_TESTS "Build the Boost.Test suite" ON)
option(VDWSPH_SANITIZE "Build library, driver and tests with ASan + UBSan (scripts/sanitize.sh)" OFF)
option(VDWSPH_FUZZ "Build the libFuzzer target for the case parser (needs clang++; docs/robustness.md)" OFF)
option(VDWSPH_BUILD_BENCH "Build the Google Benchmark target bench_rhs if benchmark is found (docs/performance.md)" ON)
option(VDWSPH_PYTHON "Build the Python module (python/) if pybind11 and NumPy are found" ON)
option(VDWSPH_MPI "Build vdwsph run's MPI domain decomposition and its tests (docs/mpi.md)" OFF)

# Applied directory-wide before any target exists, so the library, the driver and every test
# get the same instrumentation (mixing instrumented and plain objects hides container overflows).
if(VDWSPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12's -Wmaybe-uninitialized gives false positives inside libstdc++ <regex> once ASan is on
  # (src/io/h5part.cpp); silenced here only, so VDWSPH_WERROR still works with the sanitizers.
  add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endif()
include(cmake/arch.cmake) # VDWSPH_ARCH: the -march of the RHS engine only

if(VDWSPH_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VDWSPH_FUZZ needs clang++ (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

find_package(SUNDIALS 6.4 REQUIRED COMPONENTS arkode cvode nvecserial)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP COMPONENTS CXX)

# Library sources are every .cpp under src/ (one file, one job): the model, the integrators, I/O
# and analysis. tools/ (studies, sweeps, report and figures) builds on it; apps/ holds the driver.
file(GLOB_RECURSE VDWSPH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
list(FILTER VDWSPH_SOURCES EXCLUDE REGEX "/src/engine/") # cmake/engine.cmake
list(FILTER VDWSPH_SOURCES EXCLUDE REGEX "/src/mpi/")    # cmake/mpi.cmake
add_library(vdwsph_lib ${VDWSPH_SOURCES})
add_library(vdwsph::vdwsph ALIAS vdwsph_lib)
set_target_properties(vdwsph_lib PROPERTIES OUTPUT_NAME vdwsph EXPORT_NAME vdwsph)
target_include_directories(vdwsph_lib PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# HDF5 and toml++ stay out of the headers; as private dependencies of a static library they are
# still linked by its users, so cmake/vdwsphConfig.cmake.in finds them again (as targets, never
# as absolute library paths).
target_link_libraries(vdwsph_lib
  PUBLIC Eigen3::Eigen SUNDIALS::arkode SUNDIALS::cvode SUNDIALS::nvecserial
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE hdf5::hdf5 tomlplusplus::tomlplusplus)
set(VDWSPH_WITH_OPENMP ${OpenMP_CXX_FOUND})
if(OpenMP_CXX_FOUND)
  target_link_libraries(vdwsph_lib PUBLIC OpenMP::OpenMP_CXX)
endif()
# -Wconversion: implicit narrowing and integer-to-floating conversions are errors in CI too
# (-Wsign-conversion is not on: size_t against Eigen::Index / sunindextype indices is everywhere
# in the particle loops, and a cast at each would add noise, not safety).
set(VDWSPH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion)
if(VDWSPH_WERROR)
  list(APPEND VDWSPH_WARNINGS -Werror)
endif()
target_compile_options(vdwsph_lib PRIVATE ${VDWSPH_WARNINGS})
include(cmake/engine.cmake)

add_subdirectory(tools)

# The driver reads its data (the default case of `vdwsph study`) relative to its own location:
# <bindir>/../<datadir>/vdwsph once installed, <its folder>/<datadir>/vdwsph in the build tree.
include(GNUInstallDirs)
file(RELATIVE_PATH VDWSPH_DATA_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
  ${CMAKE_INSTALL_FULL_DATADIR}/vdwsph)
configure_file(cases/default_drop.toml
  ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/vdwsph/default_drop.toml COPYONLY)
add_executable(vdwsph apps/main.cpp apps/data_files.cpp apps/theory_command.cpp)
target_link_libraries(vdwsph PRIVATE vdwsph_tools CLI11::CLI11)
target_compile_options(vdwsph PRIVATE ${VDWSPH_WARNINGS})
target_compile_definitions(vdwsph PRIVATE VDWSPH_INSTALLED_DATA="${VDWSPH_DATA_FROM_BIN}"
  VDWSPH_BUILD_DATA="${CMAKE_INSTALL_DATADIR}/vdwsph")
if(VDWSPH_MPI)
  include(cmake/mpi.cmake)
endif()

# The package exports the library alone, as vdwsph::vdwsph; the driver is installed beside it.
include(CMakePackageConfigHelpers)
install(TARGETS vdwsph_lib EXPORT vdwsphTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS vdwsph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/vdwsph DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES cases/default_drop.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/vdwsph)
install(EXPORT vdwsphTargets NAMESPACE vdwsph:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vdwsph)
configure_package_config_file(cmake/vdwsphConfig.cmake.in
  ${PROJECT_BINARY_DIR}/vdwsphConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vdwsph)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vdwsphConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vdwsphConfig.cmake ${PROJECT_BINARY_DIR}/vdwsphConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vdwsph)

# The benchmark is a plain executable, outside ctest (scripts/bench.sh runs it).
if(VDWSPH_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found (Debian: libbenchmark-dev): bench_rhs is skipped")
  endif()
endif()

if(VDWSPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The Python module: not with the sanitizers (an instrumented module cannot load into python3).
if(VDWSPH_PYTHON AND NOT VDWSPH_SANITIZE)
  add_subdirectory(python)
endif()
