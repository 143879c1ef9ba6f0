csgc_stage(csgc_jit . csgc_ir csgc_interp csgc_kernels LLVM)
# LLVM's headers only in this stage's .cpp files (jit.h has none).
target_include_directories(csgc_jit SYSTEM PRIVATE ${LLVM_INCLUDE_DIRS})
separate_arguments(llvm_definitions NATIVE_COMMAND "${LLVM_DEFINITIONS}")
target_compile_definitions(csgc_jit PRIVATE ${llvm_definitions})
target_link_libraries(csgc_jit PRIVATE csgc_kernels_bitcode csgc_kernels_host)
