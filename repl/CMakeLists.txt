csgc_stage(csgc_repl . csgc_pipeline csgc_interp csgc_jit csgc_render PkgConfig::LIBEDIT)
