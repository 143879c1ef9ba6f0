csgc_stage(csgc_render . TBB::tbb fmt::fmt CLI11::CLI11)
target_link_libraries(csgc_render PUBLIC ${CMAKE_DL_LIBS})
csgc_cli_sources(cli.cpp) # the render options

# OpenImageIO in a module of its own, loaded when an image is first checked
# or written (image_writer.h): beside the executables, where the loader looks.
add_library(csgc_oiio MODULE oiio/oiio_writer.cpp)
target_include_directories(csgc_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(csgc_oiio PRIVATE PkgConfig::OIIO)
set_target_properties(csgc_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                                           CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(csgc_render PRIVATE CSGC_OIIO_MODULE="$<TARGET_FILE:csgc_oiio>")
add_dependencies(csgc_render csgc_oiio)
