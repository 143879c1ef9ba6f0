file(GLOB driver_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(csgc ${driver_sources})
target_link_libraries(csgc PRIVATE csgc_pipeline csgc_interp csgc_jit csgc_render csgc_repl CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
set_target_properties(csgc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
