# -DVDWSPH_MPI=ON: the MPI domain decomposition of `vdwsph run` (src/mpi/, docs/mpi.md), a static
# library of its own that the driver links; the serial library and build are unchanged. Debian's
# SUNDIALS MPI vectors do not link MPI themselves.
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS nvecmpiplusx)
file(GLOB VDWSPH_MPI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/mpi/*.cpp)
add_library(vdwsph_mpi STATIC ${VDWSPH_MPI_SOURCES})
target_include_directories(vdwsph_mpi PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vdwsph_mpi PUBLIC vdwsph_lib MPI::MPI_CXX SUNDIALS::nvecmpiplusx)
target_compile_options(vdwsph_mpi PRIVATE ${VDWSPH_WARNINGS})
target_link_libraries(vdwsph PRIVATE vdwsph_mpi)
target_compile_definitions(vdwsph PRIVATE VDWSPH_MPI)

# The decomposed RHS's benchmark (docs/mpi.md, "Scaling"): a plain executable, outside ctest.
add_executable(bench_mpi_rhs ${PROJECT_SOURCE_DIR}/bench/mpi_rhs.cpp)
target_link_libraries(bench_mpi_rhs PRIVATE vdwsph_mpi)
target_compile_options(bench_mpi_rhs PRIVATE ${VDWSPH_WARNINGS})
