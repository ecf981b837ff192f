#pragma once
// The images a scene's materials sample, decoded for drawing: PNG and JPEG through stb_image,
// each once per TextureCache, with bounded size (a crafted header cannot ask for gigabytes).
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "animkit/scene/scene.h"

namespace animkit::render {

/// Decoded RGBA8 pixels (first row at the top, as the file stores them) and how to sample them
/// (glTF sampler enums). `id` is unique per decoded image in the process (GL caches key on it).
struct TextureImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
  int wrap_s = 10497, wrap_t = 10497, mag_filter = -1, min_filter = -1;
  uint64_t id = 0;
};

/// Larger images (width × height) are an InputError.
inline constexpr int64_t kMaxTexturePixels = int64_t(1) << 24;

/// PNG or JPEG bytes → RGBA8. InputError(file, where) for bytes stb_image cannot decode or an
/// image beyond kMaxTexturePixels.
TextureImage decode_image(const std::vector<unsigned char>& bytes, const std::string& file, const std::string& where);

/// A scene's textures, decoded when first asked for.
class TextureCache {
 public:
  explicit TextureCache(const Scene& scene) : scene_(scene) {}
  /// The decoded texture `index` of Scene::textures, or nullptr when it names no image (or the
  /// image has no bytes animkit can read). InputError for an image that does not decode.
  const TextureImage* get(int index);

 private:
  const Scene& scene_;
  std::map<int, TextureImage> decoded_;
  std::map<int, bool> missing_;
};

}  // namespace animkit::render
