#include "yawscan/drivers/png_image.hpp"

#include <png.h>

#include <csetjmp>

namespace yawscan::drivers {
namespace {

// libpng's callbacks: errors longjmp back to encode_rows(); warnings are dropped.
struct PngSink {
  std::vector<std::uint8_t>* out;
  bool failed = false;
};

void png_write_cb(png_structp png, png_bytep data, png_size_t n) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  if (sink->failed) return;
  try {
    sink->out->insert(sink->out->end(), data, data + n);
  } catch (...) {
    sink->failed = true;
  }
}
void png_flush_cb(png_structp) {}
[[noreturn]] void png_error_cb(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void png_warning_cb(png_structp, png_const_charp) {}

// Holds no C++ object with a destructor: libpng's errors longjmp into this frame.
bool encode_rows(png_structp png, png_infop info, png_bytepp rows, png_uint_32 w, png_uint_32 h) {
  if (setjmp(png_jmpbuf(png))) return false;  // NOLINT(cert-err52-cpp): libpng's error model
  png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

std::vector<std::uint8_t> encode_png_rgb(int width, int height, std::span<const std::uint8_t> rgb) {
  if (width <= 0 || height <= 0 || rgb.size() != std::size_t(width) * std::size_t(height) * 3)
    return {};
  std::vector<std::uint8_t> out;
  PngSink sink{&out};
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_error_cb, png_warning_cb);
  if (png == nullptr) return {};
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return {};
  }
  // libpng takes non-const rows; it only reads them.
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[std::size_t(y)] =
        const_cast<png_bytep>(rgb.data() + std::size_t(y) * std::size_t(width) * 3);
  png_set_write_fn(png, &sink, png_write_cb, png_flush_cb);
  const bool ok = encode_rows(png, info, rows.data(), static_cast<png_uint_32>(width),
                              static_cast<png_uint_32>(height));
  png_destroy_write_struct(&png, &info);
  if (!ok || sink.failed) return {};
  return out;
}

}  // namespace yawscan::drivers
