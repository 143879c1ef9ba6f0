# The C ABI header and the shared numeric kernels (header-only).
add_library(csgc_kernels INTERFACE)
target_include_directories(csgc_kernels INTERFACE ${PROJECT_SOURCE_DIR})

# The kernels as LLVM bitcode for the JIT (compiler/jit): clang++ compiles
# kernels/bitcode.cpp at build time, once with FMA contraction off (the
# default, IEEE as the interpreter computes) and once with it on (the JIT's
# FMA mode); a cmake -P script turns each .bc, and csgc.h (which generated
# object-file headers repeat), into a C++ byte array.
find_program(CSGC_CLANGXX NAMES clang++-19 clang++ HINTS ${LLVM_TOOLS_BINARY_DIR} REQUIRED)
set(bitcode_source ${CMAKE_CURRENT_SOURCE_DIR}/kernels/bitcode.cpp)
file(GLOB kernel_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.h)
set(embed_script ${CMAKE_CURRENT_SOURCE_DIR}/embed_bytes.cmake)
set(embedded_sources)
foreach(contract off fast)
  set(bc ${CMAKE_CURRENT_BINARY_DIR}/kernels_${contract}.bc)
  add_custom_command(OUTPUT ${bc}
    COMMAND ${CSGC_CLANGXX} -std=c++20 -O2 -g0 -emit-llvm -c -ffp-contract=${contract}
            -fno-math-errno -fno-exceptions -fno-rtti -fno-stack-protector
            # scalar IR: the JIT vectorizes the scene code itself (packets)
            -fno-slp-vectorize -fno-vectorize
            # (vector arguments of always-inlined helpers: no ABI is crossed;
            # span_packet.h's loops unroll in the JIT, where their trip
            # counts are constants, not here)
            -Wno-psabi -Wno-pass-failed
            -I${PROJECT_SOURCE_DIR}
            -MD -MF ${bc}.d ${bitcode_source} -o ${bc}
    DEPENDS ${bitcode_source} ${kernel_headers}
    DEPFILE ${bc}.d
    COMMENT "Compiling the kernels to LLVM bitcode (fp-contract=${contract})"
    VERBATIM)
  set(cpp ${CMAKE_CURRENT_BINARY_DIR}/kernels_${contract}_bc.cpp)
  add_custom_command(OUTPUT ${cpp}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${bc} -DOUTPUT=${cpp} -DSYMBOL=kKernelsBitcode_${contract}
            -P ${embed_script}
    DEPENDS ${bc} ${embed_script}
    VERBATIM)
  list(APPEND embedded_sources ${cpp})
endforeach()
set(header_cpp ${CMAKE_CURRENT_BINARY_DIR}/csgc_h_text.cpp)
add_custom_command(OUTPUT ${header_cpp}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/csgc.h -DOUTPUT=${header_cpp}
          -DSYMBOL=kCsgcHeaderText -P ${embed_script}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/csgc.h ${embed_script}
  VERBATIM)
list(APPEND embedded_sources ${header_cpp})
# csgc::embedded::<SYMBOL>[] and <SYMBOL>Size, see embed_bytes.cmake.
add_library(csgc_kernels_bitcode STATIC ${embedded_sources})

# The table walks compiled into csgc for its JIT (compiler/jit/host_kernels.h)
# by the same clang++ and flags as the bitcode: GCC's code for them ran 2-3
# times slower. Not instrumented in sanitizer builds (like the bitcode).
# csgc_host_object(OUT SOURCE FLAGS...): one such object.
function(csgc_host_object out source)
  string(REPLACE ";" " " flags "${ARGN}")
  add_custom_command(OUTPUT ${out}
    COMMAND ${CSGC_CLANGXX} -std=c++20 -O2 -g0 -fPIC -ffp-contract=off
            -fno-math-errno -fno-exceptions -fno-rtti -fno-stack-protector -Wno-psabi ${ARGN}
            -I${PROJECT_SOURCE_DIR}
            -MD -MF ${out}.d -c ${source} -o ${out}
    DEPENDS ${source} ${kernel_headers}
    DEPFILE ${out}.d
    COMMENT "Compiling ${source} for the JIT's host (clang++ ${flags})"
    VERBATIM)
endfunction()
set(host_objs ${CMAKE_CURRENT_BINARY_DIR}/host_walks.o)
csgc_host_object(${host_objs} ${CMAKE_CURRENT_SOURCE_DIR}/kernels/host_walks.cpp)
# The packet walks of AVX2 and AVX-512 hosts, each built for its instruction
# set (host_packets.cpp), in a kernel namespace of its own; hosts that are
# not x86-64 get empty lists.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(host_isas avx2 avx512)
else()
  set(host_isas none)
endif()
foreach(isa ${host_isas})
  if(isa STREQUAL avx2)
    set(isa_flags -mavx2 -DCSGC_HOST_PACKETS=8)
  elseif(isa STREQUAL avx512)
    set(isa_flags -mavx512f -DCSGC_HOST_PACKETS=16)
  else()
    set(isa_flags -DCSGC_HOST_PACKETS=0)
  endif()
  set(obj ${CMAKE_CURRENT_BINARY_DIR}/host_packets_${isa}.o)
  csgc_host_object(${obj} ${CMAKE_CURRENT_SOURCE_DIR}/kernels/host_packets.cpp ${isa_flags}
                   -DCSGC_KERNELS_ISA=${isa})
  list(APPEND host_objs ${obj})
endforeach()
add_library(csgc_kernels_host STATIC ${host_objs})
set_target_properties(csgc_kernels_host PROPERTIES LINKER_LANGUAGE CXX)
