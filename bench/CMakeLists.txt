# `csgc bench`: ray sets, methods, timings and reports (bench/*.cpp), linked
# into the driver from here so the driver's own list stays as it is.
csgc_stage(csgc_bench . csgc_pipeline csgc_interp csgc_jit TBB::tbb fmt::fmt nlohmann_json::nlohmann_json)
target_link_libraries(csgc PRIVATE csgc_bench)
target_compile_definitions(csgc PRIVATE CSGC_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plot_bench.py")

# csgc_jit_bench FILE.csg [rays]: the JIT's compile latency and ray rates.
add_executable(csgc_jit_bench jit/jit_bench.cpp)
target_link_libraries(csgc_jit_bench PRIVATE csgc_pipeline csgc_interp csgc_jit csgc_allocator)

# csgc_scale_bench FILE.csg [--embree] [--rounds N]: compile time, max RSS and primary-ray
# rate as scenes grow (tools/gen_spheres.py), optionally against Embree 3.
add_executable(csgc_scale_bench scale_bench.cpp)
target_link_libraries(csgc_scale_bench PRIVATE csgc_pipeline csgc_interp csgc_allocator)
# csgc_scale_bench_jit FILE.csg --jit: the same, with the JIT's rate (LLVM
# linked in, so its max RSS is not the interpreter's).
add_executable(csgc_scale_bench_jit scale_bench.cpp)
target_compile_definitions(csgc_scale_bench_jit PRIVATE CSGC_SCALE_JIT)
target_link_libraries(csgc_scale_bench_jit PRIVATE csgc_pipeline csgc_interp csgc_jit csgc_allocator)
find_library(CSGC_EMBREE3 embree3)
find_path(CSGC_EMBREE3_INCLUDE embree3/rtcore.h)
if(CSGC_EMBREE3 AND CSGC_EMBREE3_INCLUDE)
  # Both: csgc_scale_bench_jit --jit --embree sets the JIT against Embree in
  # one process, the same minutes.
  foreach(bench csgc_scale_bench csgc_scale_bench_jit)
    target_include_directories(${bench} PRIVATE ${CSGC_EMBREE3_INCLUDE})
    target_link_libraries(${bench} PRIVATE ${CSGC_EMBREE3})
    target_compile_definitions(${bench} PRIVATE CSGC_HAVE_EMBREE)
  endforeach()
endif()
