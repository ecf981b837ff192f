#include "animkit/render/image.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"

// stb's implementations, static (internal linkage) so they cannot clash with another copy
// elsewhere in a program that links animkit.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image.h>
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace animkit::render {

Image::Image(int w, int h, Rgb fill) : width(w), height(h), rgb(static_cast<size_t>(w) * h * 3) {
  for (size_t i = 0; i < rgb.size(); i += 3) rgb[i] = fill.r, rgb[i + 1] = fill.g, rgb[i + 2] = fill.b;
}

void Image::blend(int x, int y, Rgb c, float a) {
  if (x < 0 || y < 0 || x >= width || y >= height || !(a > 0)) return;
  a = std::min(a, 1.0f);
  uint8_t* p = at(x, y);
  const uint8_t src[3] = {c.r, c.g, c.b};
  for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>(std::lround(p[k] + (src[k] - p[k]) * a));
}

std::vector<uint8_t> encode_png(const Image& image) {
  std::vector<uint8_t> out;
  auto sink = [](void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<uint8_t>*>(ctx);
    v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  if (image.empty() ||
      !stbi_write_png_to_func(sink, &out, image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw EnvironmentError(
        "", "png: cannot encode an image of " + std::to_string(image.width) + "x" + std::to_string(image.height));
  return out;
}

void save_png(const Image& image, const std::string& path) {
  const std::vector<uint8_t> bytes = encode_png(image);
  write_file_atomic(path,
                    [&](std::ostream& out) { out.write(reinterpret_cast<const char*>(bytes.data()), bytes.size()); });
}

Image load_png(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load_from_memory(bytes.data(), static_cast<int>(bytes.size()), &w, &h, &n, 3);
  if (!data) throw InputError(path, "", std::string("not a readable PNG: ") + stbi_failure_reason());
  Image img;
  img.width = w, img.height = h;
  img.rgb.assign(data, data + static_cast<size_t>(w) * h * 3);
  stbi_image_free(data);
  return img;
}

ImageDifference compare_images(const Image& a, const Image& b, int tolerance) {
  ImageDifference d;
  d.same_size = a.width == b.width && a.height == b.height && a.rgb.size() == b.rgb.size();
  if (!d.same_size) {
    d.fraction_over_tolerance = 1;
    d.max_channel_difference = 255;
    return d;
  }
  long over = 0;
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); i += 3) {
    int worst = 0;
    for (int k = 0; k < 3; ++k) {
      const int diff = std::abs(int(a.rgb[i + k]) - int(b.rgb[i + k]));
      worst = std::max(worst, diff);
      sum += diff;
    }
    d.max_channel_difference = std::max(d.max_channel_difference, worst);
    over += worst > tolerance;
  }
  const double pixels = static_cast<double>(a.rgb.size() / 3);
  d.fraction_over_tolerance = pixels > 0 ? over / pixels : 0;
  d.mean_channel_difference = pixels > 0 ? sum / (3 * pixels) : 0;
  return d;
}

PixelBox foreground_box(const Image& image, const Image& background, int tolerance) {
  PixelBox box;
  if (image.width != background.width || image.height != background.height) return box;
  box.x0 = image.width, box.y0 = image.height;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const uint8_t *p = image.at(x, y), *q = background.at(x, y);
      int worst = 0;
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(int(p[k]) - int(q[k])));
      if (worst <= tolerance) continue;
      ++box.count;
      box.x0 = std::min(box.x0, x), box.x1 = std::max(box.x1, x);
      box.y0 = std::min(box.y0, y), box.y1 = std::max(box.y1, y);
    }
  if (box.count == 0) box.x0 = 0, box.y0 = 0, box.x1 = -1, box.y1 = -1;
  return box;
}

}  // namespace animkit::render
