file(GLOB driver_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(csgc ${driver_sources})
target_link_libraries(csgc PRIVATE csgc_pipeline csgc_interp csgc_jit csgc_render csgc_repl CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
set_target_properties(csgc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# Option handling only (`csgc query`'s loop, the line reader and the output
# files keep the build's optimization).
csgc_cli_sources(main.cpp common.cpp cmd_bench.cpp cmd_check.cpp cmd_compile.cpp cmd_dump.cpp cmd_render.cpp
                 cmd_repl.cpp)

# The executables' allocator: jemalloc with transparent huge pages
# (allocator/jemalloc_conf.cpp says why), or the C library's malloc. Sanitizer
# builds keep the C library's: ASan replaces malloc itself.
set(CSGC_ALLOCATOR jemalloc CACHE STRING "malloc of csgc's executables: jemalloc or system")
set_property(CACHE CSGC_ALLOCATOR PROPERTY STRINGS jemalloc system)
add_library(csgc_allocator INTERFACE)
if(CSGC_ALLOCATOR STREQUAL "jemalloc" AND NOT CSGC_SANITIZE)
  pkg_check_modules(JEMALLOC IMPORTED_TARGET jemalloc)
  if(JEMALLOC_FOUND)
    target_sources(csgc_allocator INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/allocator/jemalloc_conf.cpp)
    target_link_libraries(csgc_allocator INTERFACE PkgConfig::JEMALLOC)
  else()
    message(WARNING "jemalloc not found (libjemalloc-dev): csgc uses the C library's malloc")
  endif()
endif()
target_link_libraries(csgc PRIVATE csgc_allocator)
