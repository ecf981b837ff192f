// decode_image and TextureCache (texture.h).
#include "animkit/render/texture.h"

#include <atomic>
#include <climits>

#include "animkit/core/error.h"

// stb_image, private to this file (another library may link its own copy): PNG and JPEG only.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STBI_NO_STDIO
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wcast-qual"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace animkit::render {

TextureImage decode_image(const std::vector<unsigned char>& bytes, const std::string& file, const std::string& where) {
  if (bytes.empty() || bytes.size() > static_cast<size_t>(INT_MAX))
    throw InputError(file, where, bytes.empty() ? "the image is empty" : "the image is larger than 2 GiB");
  const int size = static_cast<int>(bytes.size());
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(bytes.data(), size, &w, &h, &channels))
    throw InputError(file, where, std::string("not a PNG or JPEG image animkit can decode (") + stbi_failure_reason() + ")");
  if (w <= 0 || h <= 0 || int64_t(w) * h > kMaxTexturePixels)
    throw InputError(file, where,
                     std::to_string(w) + "x" + std::to_string(h) + " pixels, more than animkit's limit of " +
                         std::to_string(kMaxTexturePixels) + " for a texture");
  unsigned char* pixels = stbi_load_from_memory(bytes.data(), size, &w, &h, &channels, 4);
  if (!pixels) throw InputError(file, where, std::string("the image does not decode (") + stbi_failure_reason() + ")");
  TextureImage t;
  t.width = w;
  t.height = h;
  t.rgba.assign(pixels, pixels + size_t(4) * w * h);
  stbi_image_free(pixels);
  static std::atomic<uint64_t> next_id{1};
  t.id = next_id++;
  return t;
}

const TextureImage* TextureCache::get(int index) {
  if (index < 0 || static_cast<size_t>(index) >= scene_.textures.size()) return nullptr;
  if (auto it = decoded_.find(index); it != decoded_.end()) return &it->second;
  if (missing_.count(index)) return nullptr;
  const Texture& tex = scene_.textures[index];
  if (tex.image < 0 || static_cast<size_t>(tex.image) >= scene_.images.size() || !scene_.images[tex.image].bytes) {
    missing_[index] = true;
    return nullptr;
  }
  const std::string where = "images[" + std::to_string(tex.image) + "]";
  TextureImage t = decode_image(scene_.images[tex.image].bytes(), scene_.source, where);
  t.wrap_s = tex.wrap_s;
  t.wrap_t = tex.wrap_t;
  t.mag_filter = tex.mag_filter;
  t.min_filter = tex.min_filter;
  return &decoded_.emplace(index, std::move(t)).first->second;
}

}  // namespace animkit::render
