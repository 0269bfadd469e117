# -DVDWSPH_MPI=ON: the decomposition's tests (tests/mpi/), each on 1, 2, 3 and 4 ranks, label mpi
# (ctest -L mpi). More ranks than cores: Open MPI needs --oversubscribe, and as root its two
# OMPI_ALLOW_RUN_AS_ROOT variables.
set(VDWSPH_MPIEXEC_FLAGS ${MPIEXEC_PREFLAGS})
if(MPI_CXX_LIBRARY_VERSION_STRING MATCHES "Open MPI")
  list(APPEND VDWSPH_MPIEXEC_FLAGS --oversubscribe)
endif()
set(VDWSPH_MPI_TEST_ENV OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  OMPI_MCA_rmaps_base_oversubscribe=1)
file(GLOB VDWSPH_MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_*.cpp)
foreach(src ${VDWSPH_MPI_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vdwsph_mpi Boost::unit_test_framework)
  target_compile_definitions(${name} PRIVATE BOOST_TEST_DYN_LINK)
  target_compile_options(${name} PRIVATE ${VDWSPH_WARNINGS})
  foreach(np 1 2 3 4)
    add_test(NAME ${name}_np${np} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np}
      ${VDWSPH_MPIEXEC_FLAGS} $<TARGET_FILE:${name}> ${MPIEXEC_POSTFLAGS})
    set_tests_properties(${name}_np${np} PROPERTIES LABELS mpi TIMEOUT 600
      ENVIRONMENT "${VDWSPH_MPI_TEST_ENV}")
  endforeach()
endforeach()

# The command line over ranks: snapshots and checkpoint of 1-4 ranks byte for byte the same, and
# a checkpoint of 2 ranks continued on 3.
add_test(NAME mpi_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_cli.sh $<TARGET_FILE:vdwsph>
  ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE} ${VDWSPH_MPIEXEC_FLAGS})
set_tests_properties(mpi_cli PROPERTIES LABELS mpi TIMEOUT 600 ENVIRONMENT "${VDWSPH_MPI_TEST_ENV}")
