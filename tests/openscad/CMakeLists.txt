# OpenSCAD conformance: csgc must agree with OpenSCAD on what a model is.
#
# openscad/mesh         the witness code (STL loader, BVH, ray-triangle) and
#                       the export helpers, on hand-made meshes; always runs
# openscad/export       runs OpenSCAD on its shipped examples (.csg and STL),
#                       cached in this build folder; a ctest fixture, so the
#                       CGAL render time is not charged to the test below
# openscad/conformance  parses every pure-3D example and casts rays against
#                       the long double reference and the STL; every other
#                       example must fail with an error naming its first
#                       unsupported node
# Both skip (exit 77) when openscad or its examples are not installed.
set(CSGC_OPENSCAD_EXAMPLES "/usr/share/openscad/examples" CACHE PATH
    "OpenSCAD's example folder (category folders of .scad files)")
# $fn of the meshes. Not the 200 one might want: OpenSCAD 2021.01 renders with
# CGAL Nef polyhedra, whose time grows with the facet count (~n^2 for a
# sphere), and at $fn = 200 a single cube-and-sphere example (CSG.scad) took
# 585 s here (a loaded 2-core machine); at 24 all 17 pure-3D examples take a few minutes, once
# (cached). The comparison stays strict at any n: its bound is derived from n
# (a facet's sagitta, r(1 - cos(pi/n)) and r(1 - cos(sqrt(2) pi/n)) for
# spheres), and the worst ray reaches 0.99 of it. Set 200 for a finer check.
set(CSGC_OPENSCAD_FN 24 CACHE STRING "\$fn for the meshes OpenSCAD renders")

add_library(csgc_openscad_witness STATIC mesh.cpp exports.cpp)
target_include_directories(csgc_openscad_witness PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(openscad_mesh_tests mesh_test.cpp)
target_link_libraries(openscad_mesh_tests PRIVATE csgc_openscad_witness Catch2::Catch2)
add_test(NAME openscad/mesh COMMAND openscad_mesh_tests)

add_executable(openscad_conformance conformance.cpp)
target_link_libraries(openscad_conformance PRIVATE csgc_openscad_witness csgc_pipeline csgc_interp csgc_jit fmt::fmt)

set(conformance_args --examples ${CSGC_OPENSCAD_EXAMPLES}
    --cache ${CMAKE_CURRENT_BINARY_DIR}/exports --fn ${CSGC_OPENSCAD_FN})
add_test(NAME openscad/export COMMAND openscad_conformance ${conformance_args} --export-only)
set_tests_properties(openscad/export PROPERTIES FIXTURES_SETUP openscad_exports
    SKIP_RETURN_CODE 77 TIMEOUT 3600)
# The JIT takes seconds per scene of tens of leaves; larger scenes run on the
# interpreter here (the same kernels) to keep this test quick.
add_test(NAME openscad/conformance COMMAND openscad_conformance ${conformance_args} --jit-max-leaves 16)
set_tests_properties(openscad/conformance PROPERTIES FIXTURES_REQUIRED openscad_exports
    SKIP_RETURN_CODE 77 TIMEOUT 120)
