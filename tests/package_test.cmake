# The installed CMake package, end to end (ctest package_consumer): installs the build at
# BUILD_DIR into the fresh prefix WORK_DIR/prefix, checks what the export carries, then
# configures, builds and runs tests/package_consumer against that prefix.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DCXX_COMPILER=... [-DCXX_LAUNCHER=...]
#         [-DCXX_FLAGS=...] [-DGENERATOR=...] -P package_test.cmake
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR CXX_COMPILER)
  if(NOT ${v})
    message(FATAL_ERROR "package_test.cmake: -D${v}=... is required")
  endif()
endforeach()

function(run_step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (exit ${rc}):\n${out}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run_step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# The export is relocatable and names one target: no path of the source or build tree (the
# prefix lies inside the build tree, so an absolute prefix path is caught too), no library file
# of a dependency (those come from find_dependency as targets), no executable.
file(GLOB exports ${prefix}/lib*/cmake/vdwsph/*.cmake)
if(NOT exports)
  message(FATAL_ERROR "no package files under ${prefix}/lib*/cmake/vdwsph")
endif()
foreach(f ${exports})
  file(READ ${f} text)
  foreach(bad ${SOURCE_DIR} ${BUILD_DIR} libhdf5 libtomlplusplus add_executable)
    string(FIND "${text}" "${bad}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} contains '${bad}'")
    endif()
  endforeach()
endforeach()

# The installed driver finds its default case in the installed data folder.
set(default_case ${prefix}/share/vdwsph/default_drop.toml)
if(NOT EXISTS ${default_case})
  message(FATAL_ERROR "${default_case} was not installed")
endif()
run_step("vdwsph study --help" ${prefix}/bin/vdwsph study --help)
string(FIND "${step_output}" "${default_case}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the installed vdwsph study does not default to ${default_case}:\n"
                      "${step_output}")
endif()

set(configure ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package_consumer -B ${WORK_DIR}/build
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(GENERATOR)
  list(APPEND configure -G ${GENERATOR})
endif()
if(CXX_LAUNCHER)
  list(APPEND configure -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_LAUNCHER})
endif()
if(CXX_FLAGS)
  list(APPEND configure "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CXX_FLAGS}")
endif()
run_step("configuring the consumer" ${configure})
run_step("building the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run_step("running the consumer" ${WORK_DIR}/build/consumer)
message(STATUS "consumer: ${step_output}")
