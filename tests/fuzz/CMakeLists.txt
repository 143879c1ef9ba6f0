# tests/fuzz: libFuzzer targets, a project of their own so that they build with
# clang (-fsanitize=fuzzer) without LLVM, OIIO or the JIT. tools/fuzz.sh
# configures it:
#   cmake -S tests/fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14
# The front end's sources are compiled straight into each target, so the whole
# path from bytes to scene IR is instrumented.
cmake_minimum_required(VERSION 3.25)
project(csgc_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (-fsanitize=fuzzer)")
endif()

get_filename_component(CSGC_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(fmt REQUIRED)

set(sanitizers -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
add_compile_options(-ffp-contract=off -fno-omit-frame-pointer)

# The front end: source -> parse -> check -> lower -> scene IR.
set(front_dirs source parse check ir lower pipeline)
set(front_sources)
foreach(dir ${front_dirs})
  file(GLOB s CONFIGURE_DEPENDS ${CSGC_ROOT}/compiler/${dir}/*.cpp)
  list(APPEND front_sources ${s})
endforeach()
file(GLOB interp_sources CONFIGURE_DEPENDS ${CSGC_ROOT}/compiler/interp/*.cpp)

# Objects instrumented for coverage and the sanitizers, shared by the targets.
add_library(csgc_fuzz_front OBJECT ${front_sources})
add_library(csgc_fuzz_interp OBJECT ${interp_sources})
add_library(csgc_fuzz_query OBJECT ${CSGC_ROOT}/driver/query_line.cpp)
foreach(lib csgc_fuzz_front csgc_fuzz_interp csgc_fuzz_query)
  target_include_directories(${lib} PUBLIC ${CSGC_ROOT})
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  target_link_libraries(${lib} PUBLIC fmt::fmt)
endforeach()

function(csgc_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} fmt::fmt)
  target_include_directories(${name} PRIVATE ${CSGC_ROOT})
  target_compile_options(${name} PRIVATE ${sanitizers})
  target_link_options(${name} PRIVATE ${sanitizers})
endfunction()

csgc_fuzz_target(fuzz_compile csgc_fuzz_front)
csgc_fuzz_target(fuzz_query_line csgc_fuzz_query)
csgc_fuzz_target(fuzz_interp csgc_fuzz_front csgc_fuzz_interp)
