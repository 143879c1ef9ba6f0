# One Catch2 executable (tests/unit/*.cpp) plus the file-driven language tests.
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(csgc_tests ${unit_sources})
target_link_libraries(csgc_tests PRIVATE csgc_pipeline csgc_interp csgc_jit csgc_render Catch2::Catch2 fmt::fmt
                                         PkgConfig::OIIO) # render_files.cpp reads the images back
find_package(ZLIB REQUIRED) # (and inflates a PNG's rows: render_files.cpp)
target_link_libraries(csgc_tests PRIVATE ZLIB::ZLIB)
target_compile_definitions(csgc_tests PRIVATE CSGC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CSGC_BINARY="$<TARGET_FILE:csgc>")
add_dependencies(csgc_tests csgc)
# main.cpp is Catch2's own implementation (CATCH_CONFIG_MAIN), the suite's
# largest object (74 s at -O3, 177 s under ASan + UBSan at -O1, on 2
# cores): test framework, not csgc's code, so it builds unoptimized and,
# in sanitized builds, uninstrumented (its reports would be Catch2's).
set_source_files_properties(unit/main.cpp PROPERTIES
  COMPILE_OPTIONS "-O0;-g0;$<$<BOOL:${CSGC_SANITIZE}>:-fno-sanitize=all>" SKIP_PRECOMPILE_HEADERS ON)
# Catch2's header, parsed once for the other test files (about a fifth of
# each one's compile).
target_precompile_headers(csgc_tests PRIVATE <catch2/catch.hpp>)
# One ctest entry per source file (Catch2's -# adds a [#file] tag to each test
# case): a few dozen processes instead of one per test case keeps the suite's
# start-up cost small. Hidden tests ([.figures], [.latency]) print figures and
# run only when asked for by name.
foreach(src ${unit_sources})
  get_filename_component(stem ${src} NAME_WE)
  file(STRINGS ${src} cases REGEX "TEST_CASE")
  if(cases)
    string(CONCAT filter "[" "\#" "${stem}" "]~[.]")
    add_test(NAME unit/${stem} COMMAND csgc_tests --filenames-as-tags "${filter}")
  endif()
endforeach()
# The two longest (minutes of LLVM -O3 compiles) start first, so that on a
# fresh build (no ctest cost data yet) the short ones fill the other core
# instead of waiting behind them at the end.
set_tests_properties(unit/engine_props unit/jit_compare PROPERTIES COST 1000)

# Language tests: every tests/lang/**/*.csg, checked by tests/lang/run.py.
file(GLOB_RECURSE lang_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lang/*.csg)
foreach(t ${lang_tests})
  file(RELATIVE_PATH name ${CMAKE_CURRENT_SOURCE_DIR}/lang ${t})
  add_test(NAME lang/${name} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/lang/run.py $<TARGET_FILE:csgc> ${t})
endforeach()
add_subdirectory(openscad)

# The scale benchmark's engines agree on its rays (a check of the benchmark,
# not a timing: bench/scale_bench.cpp).
set(scale_embree "")
if(CSGC_EMBREE3 AND CSGC_EMBREE3_INCLUDE)
  set(scale_embree --embree)
endif()
add_test(NAME bench/scale_agrees
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/scale_agrees.py
                 $<TARGET_FILE:csgc_scale_bench_jit> ${PROJECT_SOURCE_DIR}/tools/gen_spheres.py ${scale_embree})

# The REPL: its library in the unit tests, and its transcripts.
target_link_libraries(csgc_tests PRIVATE csgc_repl)
add_subdirectory(repl)

# facets_openscad.cpp reads OpenSCAD's STL with the conformance suite's loader.
target_link_libraries(csgc_tests PRIVATE csgc_openscad_witness)
