// cli.h: the render options as command-line flags, shared by `csgc render`
// and the REPL's `:render` so both accept exactly the same set.
#pragma once

#include "render/renderer.h"

#include <CLI/CLI.hpp>

#include <string>

namespace csgc::render {

// Adds -o/--output, --size WxH, --eye x,y,z, --look-at x,y,z, --up x,y,z,
// --fov DEG, --ortho HEIGHT, --camera=ex,ey,ez,cx,cy,cz (OpenSCAD's alias for
// --eye and --look-at), --spp N, --threads N, --precision f32|f64, --depth,
// --normals, --leaf-ids FILE, --stats, --quiet, --no-progress. Malformed
// values fail the parse with CLI::ValidationError.
void addRenderOptions(CLI::App &app, RenderOptions &opt);

// "x,y,z" -> vector; false on anything else (spaces around numbers allowed).
bool parseVec3(const std::string &text, Vec3 &out);
// "WxH" -> size; false unless both are positive integers.
bool parseSize(const std::string &text, int &width, int &height);

} // namespace csgc::render
