// image_out.h: writing a Frame through OpenImageIO, all or nothing.
//
// The format follows the extension (png, jpg, tif, exr, hdr, bmp, ...: any
// that OpenImageIO writes). Colour goes out sRGB-encoded (8-bit with a
// triangular dither against banding) except to exr/hdr/pfm, which keep linear
// float as their convention wants. The AOVs need a floating-point format
// (exr or tif): depth one float channel "Z" (inf on a miss), normals three
// float channels, leaf ids one channel (float in exr, int32 in tif; -1 on a
// miss).
#pragma once

#include "render/renderer.h"

#include <string>

namespace csgc::render {

// Writes every image the options name: first all to temporary files beside
// their targets, then renames them into place; on any error the temporary
// files are removed and no target is touched.
bool writeImages(const Frame &frame, const RenderOptions &opt, std::string *error);

} // namespace csgc::render
