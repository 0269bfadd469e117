find_package(Boost 1.74 REQUIRED COMPONENTS unit_test_framework)
# The tests read the cases and fixtures of this source tree (the library itself knows no path).
add_compile_definitions(VDWSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every tests/test_*.cpp is one Boost.Test executable and one ctest entry (label "unit").
# Files named tests/verify_*.cpp are slow verification (label "verification", not run by default).
# The tests of the tools layer (studies, sweeps, report, figures) link vdwsph_tools; the others
# see the model library only.
set(VDWSPH_TOOLS_TESTS test_analysis test_backend_agreement test_integrator_order test_sweep
  test_sweep_report test_work_precision_winners)
file(GLOB VDWSPH_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${VDWSPH_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  if(name IN_LIST VDWSPH_TOOLS_TESTS)
    target_link_libraries(${name} PRIVATE vdwsph_tools)
  endif()
  target_link_libraries(${name} PRIVATE vdwsph_lib Boost::unit_test_framework hdf5::hdf5)
  target_compile_definitions(${name} PRIVATE BOOST_TEST_DYN_LINK)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 600)
endforeach()
# Tests of the RHS engine's internals (src/engine/): its headers and its -march.
foreach(name test_lane_pairs test_rhs_allocation test_wavefront)
  target_link_libraries(${name} PRIVATE vdwsph_engine_internal)
endforeach()
# Every installed header compiles on its own as a consumer would include it (no -march, no engine
# include path) and reaches no engine header.
include(${CMAKE_CURRENT_SOURCE_DIR}/installed_headers.cmake)

# The command-line restart: SIGINT -> exit 130 + checkpoint, --restart, bitwise final snapshot.
add_test(NAME restart_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/restart_cli.sh $<TARGET_FILE:vdwsph> ${PROJECT_SOURCE_DIR})
set_tests_properties(restart_cli PROPERTIES LABELS unit TIMEOUT 600)

# `vdwsph run`'s refusals and guards: exit codes, messages, folder state.
add_test(NAME run_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.sh $<TARGET_FILE:vdwsph> ${PROJECT_SOURCE_DIR})
set_tests_properties(run_cli PROPERTIES LABELS unit TIMEOUT 600)

# Bad input at the command line: exit 2, the key named, nothing written.
add_test(NAME input_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/input_cli.sh $<TARGET_FILE:vdwsph> ${PROJECT_SOURCE_DIR})
set_tests_properties(input_cli PROPERTIES LABELS unit TIMEOUT 300)

# Tables from run folders refuse mixed and stale folders (study resolution, sweep gathers).
add_test(NAME gather_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gather_cli.sh $<TARGET_FILE:vdwsph>)
set_tests_properties(gather_cli PROPERTIES LABELS unit TIMEOUT 300)

# Cluster sweeps (issue 29): --list, --point, --shard and the --report-only gather agree.
add_test(NAME sweep_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli.sh $<TARGET_FILE:vdwsph> ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_cli PROPERTIES LABELS unit TIMEOUT 600)

# The installed package: install into a temporary prefix, then build and run a consumer project
# that finds it with find_package(vdwsph) and evaluates the right-hand side once.
set(VDWSPH_CONSUMER_FLAGS "")
if(VDWSPH_SANITIZE)
  set(VDWSPH_CONSUMER_FLAGS "-fsanitize=address,undefined")
endif()
add_test(NAME package_consumer COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
  -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
  -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DCXX_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
  -DCXX_FLAGS=${VDWSPH_CONSUMER_FLAGS} -DGENERATOR=${CMAKE_GENERATOR}
  -P ${CMAKE_CURRENT_SOURCE_DIR}/package_test.cmake)
set_tests_properties(package_consumer PROPERTIES LABELS unit TIMEOUT 600)

file(GLOB VDWSPH_VERIFICATION CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/verify_*.cpp)
foreach(src ${VDWSPH_VERIFICATION})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vdwsph_tools Boost::unit_test_framework)
  # Verification that drives the command-line program (sweeps) runs this build's binary.
  target_compile_definitions(${name} PRIVATE BOOST_TEST_DYN_LINK
    VDWSPH_EXECUTABLE="$<TARGET_FILE:vdwsph>")
  add_dependencies(${name} vdwsph)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS verification TIMEOUT 3600
    ENVIRONMENT "VDWSPH_VERIFICATION_DIR=${PROJECT_BINARY_DIR}/verification")
endforeach()

# The reduced resolution study of docs/resolution_study.md (about 20 minutes on 2 cores).
add_test(NAME verify_resolution
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_resolution.sh $<TARGET_FILE:vdwsph>
    ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/verification/resolution)
set_tests_properties(verify_resolution PROPERTIES LABELS verification TIMEOUT 3600)
# The same for the local-h settings, one hot and one cold drop (46 minutes on the loaded box).
add_test(NAME verify_local_h
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_local_h.sh $<TARGET_FILE:vdwsph>
    ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/verification/local_h)
set_tests_properties(verify_local_h PROPERTIES LABELS verification TIMEOUT 5400)

# libFuzzer target for the case parser (label "fuzz", not run by default): tests/fuzz/.
if(VDWSPH_FUZZ)
  add_subdirectory(fuzz)
endif()

if(VDWSPH_MPI)
  include(${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_tests.cmake)
endif()
