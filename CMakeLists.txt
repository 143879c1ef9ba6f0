cmake_minimum_required(VERSION 3.25)
project(csgc VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS ON) # __float128 / GNU extensions in the reference type
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# IEEE semantics everywhere (NUMERICS.md): no contraction behind our back.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -ffp-contract=off)

option(CSGC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(CSGC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(LLVM 19.1 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Catch2 REQUIRED)
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)

# csgc_stage(NAME DIR [DEPS...]): one pipeline stage = one library built from
# the .cpp files of one folder.
function(csgc_stage name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN})
  else() # a stage not written yet
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

# csgc_cli_sources(FILES...): sources that only declare and parse command-line
# options (CLI11, header-only) compile at -O1: -O3 of CLI11's inline code cost
# 10 of the 23 s a 19-line command took, in every file that includes it, and
# option parsing gains nothing from it. (Debug builds keep their -O0.)
function(csgc_cli_sources)
  set_source_files_properties(${ARGN} PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O1>")
endfunction()

add_subdirectory(runtime)   # C ABI header, shared kernels, their bitcode
add_subdirectory(compiler)  # source -> tokens -> AST -> solids -> IR -> interp / JIT
add_subdirectory(render)    # images through the C ABI (knows nothing of LLVM)
add_subdirectory(repl)
add_subdirectory(driver)    # the csgc executable
add_subdirectory(bench)

enable_testing()
add_subdirectory(tests)
