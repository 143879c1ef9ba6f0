# One library per stage; each folder's .cpp files are globbed.
csgc_stage(csgc_source   source   fmt::fmt)
csgc_stage(csgc_parse    parse    csgc_source)
csgc_stage(csgc_check    check    csgc_parse)
csgc_stage(csgc_ir       ir       csgc_source csgc_kernels)
csgc_stage(csgc_lower    lower    csgc_check csgc_ir)
csgc_stage(csgc_pipeline pipeline csgc_lower)
csgc_stage(csgc_interp   interp   csgc_ir csgc_kernels)
add_subdirectory(jit)
