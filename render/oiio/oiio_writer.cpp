// oiio_writer.cpp: the module libcsgc_oiio.so, the only code that calls
// OpenImageIO (image_writer.h says why it is a module).
#include "render/image_writer.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstring>
#include <string>

namespace {

void report(char *error, size_t size, std::string message) {
  if (!error || size == 0)
    return;
  while (!message.empty() && (message.back() == '\n' || message.back() == '.'))
    message.pop_back();
  std::snprintf(error, size, "%s", message.c_str());
}

OIIO::TypeDesc typeOf(int type) {
  switch (type) {
  case CSGC_IMAGE_UINT8: return OIIO::TypeDesc::UINT8;
  case CSGC_IMAGE_INT32: return OIIO::TypeDesc::INT32;
  default: return OIIO::TypeDesc::FLOAT;
  }
}

} // namespace

extern "C" {

__attribute__((visibility("default"))) int csgc_image_can_write(const char *path, char *error, size_t error_size) {
  auto writer = OIIO::ImageOutput::create(path);
  if (!writer) {
    report(error, error_size, OIIO::geterror()); // (also clears OIIO's pending message)
    return 0;
  }
  return 1;
}

__attribute__((visibility("default"))) int csgc_image_write(const char *format_path, const char *file_path,
                                                            const csgc_image *image, char *error,
                                                            size_t error_size) {
  auto writer = OIIO::ImageOutput::create(format_path);
  if (!writer) {
    report(error, error_size, OIIO::geterror());
    return 0;
  }
  OIIO::ImageSpec spec(image->w, image->h, image->channels, typeOf(image->type));
  if (image->channel_names) {
    spec.channelnames.clear();
    for (int c = 0; c < image->channels; ++c)
      spec.channelnames.emplace_back(image->channel_names[c]);
  }
  if (image->color_space)
    spec.attribute("oiio:ColorSpace", image->color_space);
  if (!std::strcmp(writer->format_name(), "png")) {
    // zlib level 4 and every row filtered by Sub, not OpenImageIO's level 6
    // with libpng choosing a filter per row: the showcase (800 x 600) wrote
    // in 0.152 s, now 0.041 s, 375,783 -> 378,902 bytes; 1920 x 1080 renders
    // of three examples 0.61 s -> 0.14-0.15 s, -2.3% to +2.5% in size. The
    // write is on the render's critical path, a quarter of the main job.
    spec.attribute("png:compressionLevel", 4);
    spec.attribute("png:filter", 0x10); // PNG_FILTER_SUB
  } else if (!std::strcmp(writer->format_name(), "tiff") && image->type == CSGC_IMAGE_UINT8) {
    // 8-bit TIFF as LZW (with OpenImageIO's horizontal predictor), not its
    // default deflate at level 6: a 1920 x 1080 render of the showcase
    // wrote in 0.480 s, as LZW 0.055 s and 4% smaller (1,431,287 ->
    // 1,375,931 bytes). Float TIFF keeps deflate (LZW: 0.17 -> 0.12 s but
    // 44% larger).
    spec.attribute("compression", "lzw");
  }
  const bool ok = writer->open(file_path, spec) && writer->write_image(typeOf(image->data_type), image->data) &&
                  writer->close();
  if (!ok)
    report(error, error_size, writer->geterror());
  return ok ? 1 : 0;
}

} // extern "C"
