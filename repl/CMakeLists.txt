csgc_stage(csgc_repl . csgc_pipeline csgc_interp csgc_jit csgc_render PkgConfig::LIBEDIT)
# The REPL reads its query numbers exactly as `csgc query` does; that reader
# lives with the driver, which is an executable, so the library takes a copy
# of its one source file (the driver's own object wins in the csgc link).
target_sources(csgc_repl PRIVATE ${PROJECT_SOURCE_DIR}/driver/query_line.cpp)
target_link_libraries(csgc_repl PUBLIC CLI11::CLI11)
