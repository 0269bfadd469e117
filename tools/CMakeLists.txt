# The tools layer above the model library: the integrator studies, the sweep runner with its
# process pool, the run report and the gnuplot figures. The driver and the tests that exercise
# them link it; its headers (tools/include) are not installed, the model API is include/vdwsph/.
file(GLOB_RECURSE VDWSPH_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(vdwsph_tools STATIC ${VDWSPH_TOOLS_SOURCES})
target_include_directories(vdwsph_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(vdwsph_tools PUBLIC vdwsph_lib PRIVATE tomlplusplus::tomlplusplus)
target_compile_options(vdwsph_tools PRIVATE ${VDWSPH_WARNINGS})
