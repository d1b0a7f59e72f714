// PNG pictures (libpng): 8-bit RGB rows in, the file's bytes out. Pure. Used by the 2D line map
// and the reconstruction's map pictures.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace yawscan::drivers {

// `rgb` holds width x height pixels, row by row from the top, 3 bytes each. Empty on failure
// (a size mismatch or libpng refusing).
std::vector<std::uint8_t> encode_png_rgb(int width, int height, std::span<const std::uint8_t> rgb);

}  // namespace yawscan::drivers
