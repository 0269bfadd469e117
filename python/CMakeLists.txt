# The Python module vdwsph (pybind11) and its examples, run by ctest with label "python".
# Built when VDWSPH_PYTHON is on (default) and pybind11 and a python3 with NumPy, h5py, SciPy and
# matplotlib are found (Debian: scripts/install_deps.sh installs them); skipped with a message
# otherwise. The package is assembled in <build>/python/vdwsph: PYTHONPATH=<build>/python.

# The interpreter: Python_EXECUTABLE when given, else the first python3 on PATH that imports the
# four packages. Debian's python3-numpy & co. belong to /usr/bin/python3; a pyenv or conda python3
# earlier on PATH usually has none of them, and a module built for it could not be tested.
set(vdwsph_python_imports "import numpy, h5py, scipy, matplotlib")
if(NOT Python_EXECUTABLE)
  string(REPLACE ":" ";" vdwsph_path_dirs "$ENV{PATH}")
  foreach(dir IN LISTS vdwsph_path_dirs)
    if(EXISTS "${dir}/python3" AND NOT Python_EXECUTABLE)
      execute_process(COMMAND "${dir}/python3" -c "${vdwsph_python_imports}"
        RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
      if(rc EQUAL 0)
        set(Python_EXECUTABLE "${dir}/python3" CACHE FILEPATH "python3 for the vdwsph module")
      endif()
    endif()
  endforeach()
endif()
if(NOT Python_EXECUTABLE)
  message(STATUS "vdwsph python: no python3 on PATH imports numpy, h5py, scipy and matplotlib "
                 "(Debian: python3-numpy python3-h5py python3-scipy python3-matplotlib): "
                 "the module is skipped")
  return()
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "vdwsph python: pybind11 (Debian: pybind11-dev) or the headers of "
                 "${Python_EXECUTABLE} (python3-dev) not found: the module is skipped")
  return()
endif()
message(STATUS "vdwsph python: module for ${Python_EXECUTABLE} (${Python_VERSION}), "
               "pybind11 ${pybind11_VERSION}")

# The module is a shared object that links the static library, whose code must then be
# position independent. -fno-semantic-interposition keeps calls inside the library inlinable
# as in a plain static build (nothing can interpose them: the library is linked in statically).
set_target_properties(vdwsph_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(vdwsph_lib PRIVATE -fno-semantic-interposition)
endif()

set(VDWSPH_PYTHON_PACKAGE ${CMAKE_CURRENT_BINARY_DIR}/vdwsph)
pybind11_add_module(vdwsph_python src/module.cpp)
set_target_properties(vdwsph_python PROPERTIES OUTPUT_NAME _vdwsph
  LIBRARY_OUTPUT_DIRECTORY ${VDWSPH_PYTHON_PACKAGE})
target_link_libraries(vdwsph_python PRIVATE vdwsph_lib)
target_compile_options(vdwsph_python PRIVATE ${VDWSPH_WARNINGS})

# The pure-Python part, copied beside the extension (re-copied when a file changes).
file(GLOB vdwsph_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vdwsph/*.py)
foreach(src IN LISTS vdwsph_python_sources)
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${VDWSPH_PYTHON_PACKAGE}/${name} COPYONLY)
endforeach()

if(VDWSPH_BUILD_TESTS)
  # Each tests/test_*.py and examples/*.py is one ctest entry, run with the build's package and
  # the build's vdwsph binary (VDWSPH_EXECUTABLE), in a fresh temporary folder of its own.
  file(GLOB vdwsph_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py
    ${CMAKE_CURRENT_SOURCE_DIR}/examples/*.py)
  foreach(src IN LISTS vdwsph_python_tests)
    get_filename_component(name ${src} NAME_WE)
    get_filename_component(kind ${src} DIRECTORY)
    get_filename_component(kind ${kind} NAME)
    set(test_name python_${kind}_${name})
    add_test(NAME ${test_name} COMMAND ${Python_EXECUTABLE} ${src})
    set_tests_properties(${test_name} PROPERTIES LABELS python TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};VDWSPH_EXECUTABLE=$<TARGET_FILE:vdwsph>;VDWSPH_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg;OMP_NUM_THREADS=1")
  endforeach()
endif()
