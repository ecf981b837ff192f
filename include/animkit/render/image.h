#pragma once
// 8-bit RGB images: what the renderer produces and the plots rasterise into, PNG in and out,
// and the comparison the reference-image tests use.
#include <cstdint>
#include <string>
#include <vector>

namespace animkit::render {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// Row-major RGB, row 0 at the top (as PNG, GIF and video frames store them).
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  ///< width × height × 3

  Image() = default;
  Image(int w, int h, Rgb fill = {});
  bool empty() const { return width <= 0 || height <= 0; }
  uint8_t* at(int x, int y) { return rgb.data() + 3 * (static_cast<size_t>(y) * width + x); }
  const uint8_t* at(int x, int y) const { return rgb.data() + 3 * (static_cast<size_t>(y) * width + x); }
  Rgb pixel(int x, int y) const {
    const uint8_t* p = at(x, y);
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb c) {
    uint8_t* p = at(x, y);
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  }
  /// Blends `c` over the pixel with coverage a in [0, 1]; ignores points outside the image.
  void blend(int x, int y, Rgb c, float a);
  bool operator==(const Image&) const = default;
};

/// Writes a PNG through write_file_atomic (nothing partial on failure); throws InputError.
void save_png(const Image& image, const std::string& path);
/// Encodes a PNG in memory.
std::vector<uint8_t> encode_png(const Image& image);
/// Reads a PNG (or any 8-bit image stb_image reads) as RGB; throws InputError.
Image load_png(const std::string& path);

/// How far two images of the same size are apart.
struct ImageDifference {
  int max_channel_difference = 0;  ///< largest |a − b| of any channel (0..255)
  double mean_channel_difference = 0;
  double fraction_over_tolerance = 0;  ///< pixels with any channel differing by more than the tolerance
  bool same_size = false;
};

/// Per-pixel comparison with a per-channel tolerance (a pixel "differs" when some channel is
/// off by more than `tolerance`). Images of different sizes give same_size = false, fraction 1.
ImageDifference compare_images(const Image& a, const Image& b, int tolerance);

/// Bounding box of the pixels that differ from `background` by more than `tolerance` in some
/// channel, and how many there are: the framing checks use it.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  ///< inclusive; empty when x1 < x0
  long count = 0;
  bool empty() const { return x1 < x0; }
};
PixelBox foreground_box(const Image& image, const Image& background, int tolerance);

}  // namespace animkit::render
