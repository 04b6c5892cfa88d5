// PNG IO with stb (static functions, so no symbol clashes with other stb users).
#include "sim/render.hpp"

#include "sim/checked_file.hpp"

#include <cstdlib>
#include <stdexcept>

#include <zlib.h>

namespace {
// stb's own deflate costs 100-150 ms on a 1024 x 768 snapshot; zlib's fastest level
// about 25 ms, and with no row filter (below) its files are also smaller. stb calls
// this for the image data and frees the result with STBIW_FREE (free).
unsigned char* zlibCompress(unsigned char* data, int data_len, int* out_len, int /*quality*/) {
  uLongf len = compressBound(static_cast<uLong>(data_len));
  auto* out = static_cast<unsigned char*>(std::malloc(len));
  if (!out) return nullptr;
  if (compress2(out, &len, data, static_cast<uLong>(data_len), Z_BEST_SPEED) != Z_OK) {
    std::free(out);
    return nullptr;
  }
  *out_len = static_cast<int>(len);
  return out;
}
}  // namespace

#define STBIW_ZLIB_COMPRESS zlibCompress
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb_image.h>

namespace {
// Row filter 0 (none), set once before any thread writes: stb's per-row filter search
// tries all five filters on every row, and the snapshots' flat colours gain nothing
// from them at zlib's fastest level.
[[maybe_unused]] const bool kPngFilterSet = (stbi_write_force_png_filter = 0, true);
}  // namespace

namespace explore {

void writePng(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::runtime_error("writePng: " + path + ": image is empty or its size is inconsistent");
  // Encoded in memory, then written with every write and close checked (stb's own
  // file writer ignores both), to a temporary name: a PNG is whole or absent.
  int len = 0;
  unsigned char* png = stbi_write_png_to_mem(image.rgb.data(), image.width * 3, image.width, image.height, 3, &len);
  if (!png) throw std::runtime_error("writePng: " + path + ": cannot encode the image");
  const std::string bytes(reinterpret_cast<const char*>(png), static_cast<std::size_t>(len));
  STBIW_FREE(png);
  writeFileAtomically(path, bytes);
}

Image readPng(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
  if (!data) throw std::runtime_error("readPng: cannot read " + path + ": " + stbi_failure_reason());
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.assign(data, data + static_cast<std::size_t>(w) * h * 3);
  stbi_image_free(data);
  return img;
}

}  // namespace explore
