// image_writer.h: the image writer, OpenImageIO in a module of its own.
//
// Debian's OpenImageIO links about 250 libraries (OpenCV, FFmpeg, DCMTK,
// ...) whose loading takes 0.4-0.5 s: linked into csgc, every command paid it
// at start-up, `csgc check` and a one-ray `csgc query` included. So the one
// file that calls OpenImageIO (oiio/oiio_writer.cpp) is built as a module,
// libcsgc_oiio.so beside the csgc executable, that the renderer loads when it
// first checks or writes an image; `csgc render` loads it on a background
// thread (preloadImageWriter) while the scene compiles.
// The module's entry points are plain C, so nothing of OpenImageIO's C++
// leaks across.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

extern "C" {

// What one image file holds: w x h pixels of `channels` channels, in
// `type`, rows top to bottom, channels interleaved.
enum csgc_image_type { CSGC_IMAGE_UINT8 = 0, CSGC_IMAGE_FLOAT = 1, CSGC_IMAGE_INT32 = 2 };
struct csgc_image {
  int w, h, channels;
  int type;                         // the file's csgc_image_type
  const char *const *channel_names; // `channels` names, or null for the format's default
  const char *color_space;          // "sRGB", "Linear", or null
  const void *data;                 // float for UINT8 and FLOAT files, int32 for INT32 ones
  int data_type;                    // the data's csgc_image_type (FLOAT or INT32)
};

// 1 when a file of this name's format can be written; else 0 and the reason.
typedef int (*csgc_image_can_write_fn)(const char *path, char *error, size_t error_size);
// Writes `image` to file_path, in the format of format_path's extension
// (the two differ: images are written beside their target and renamed);
// 1 on success, else 0 and the reason.
typedef int (*csgc_image_write_fn)(const char *format_path, const char *file_path, const csgc_image *image,
                                   char *error, size_t error_size);
}

namespace csgc::render {

struct ImageWriter {
  csgc_image_can_write_fn canWrite;
  csgc_image_write_fn write;
};

// The loaded writer, loading it on first use (once, from any thread);
// nullptr and *error when the module cannot be loaded.
const ImageWriter *imageWriter(std::string *error);

// Starts loading the writer on a background thread and returns at once.
// The load first waits for releaseImageWriterPreload(), or for `hold` at
// most: glibc (2.36) holds the dynamic loader's TLS lock for the whole of a
// dlopen, so a thread the program starts meanwhile waits for the load to
// end (the JIT's compile thread: 0.17-0.19 s here). A caller that starts
// threads soon releases the load once they run; a slow one (a large
// scene's front end) lets it start after `hold`.
void preloadImageWriter(std::chrono::milliseconds hold);
void releaseImageWriterPreload();

} // namespace csgc::render
