# The RHS engine (src/engine/): an object library built with the engine's -march (arch.cmake),
# whose objects go into vdwsph_lib. Its headers are private; vdwsph_engine_internal gives them,
# with the same -march, to the tests and benchmarks that reach into the engine.
file(GLOB VDWSPH_ENGINE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/engine/*.cpp)
add_library(vdwsph_engine OBJECT ${VDWSPH_ENGINE_SOURCES})
add_library(vdwsph_engine_internal INTERFACE)
target_include_directories(vdwsph_engine_internal INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vdwsph_engine_internal INTERFACE vdwsph_arch)
target_include_directories(vdwsph_engine PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vdwsph_engine PRIVATE vdwsph_engine_internal Eigen3::Eigen
  SUNDIALS::nvecserial nlohmann_json::nlohmann_json)
if(OpenMP_CXX_FOUND)
  target_link_libraries(vdwsph_engine PRIVATE OpenMP::OpenMP_CXX)
endif()
# The objects are compiled as vdwsph_lib's own are (its options and position independence, which a
# later directory may set: python/ does), plus the engine's -march.
target_compile_options(vdwsph_engine PRIVATE $<TARGET_PROPERTY:vdwsph_lib,COMPILE_OPTIONS>
  $<$<BOOL:$<TARGET_PROPERTY:vdwsph_lib,POSITION_INDEPENDENT_CODE>>:${CMAKE_CXX_COMPILE_OPTIONS_PIC}>)
target_sources(vdwsph_lib PRIVATE $<TARGET_OBJECTS:vdwsph_engine>)
