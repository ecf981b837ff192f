// The glTF a scene was read from (gltf_source.h), and the exact comparisons that tell the writer
// which parts a verb left as they were.
#include "animkit/io/gltf_source.h"

#include <cstring>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/gltf_layout.h"

namespace animkit::detail {

namespace {

// Bitwise, so that -0 vs 0 or a changed NaN payload is a change too (the writer then rewrites
// the part, which is never wrong; keeping a changed part would be).
template <class T>
bool same_bits(const T* a, const T* b, size_t n) {
  return n == 0 || std::memcmp(a, b, n * sizeof(T)) == 0;
}
template <class T>
bool same_vec(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && same_bits(a.data(), b.data(), a.size());
}
bool same_transform(const Transform& a, const Transform& b) {
  return same_bits(a.translation.data(), b.translation.data(), 3) &&
         same_bits(a.rotation.coeffs().data(), b.rotation.coeffs().data(), 4) &&
         same_bits(a.scale.data(), b.scale.data(), 3);
}

}  // namespace

bool same_points(const Points& a, const Points& b) {
  return a.rows() == b.rows() && same_bits(a.data(), b.data(), static_cast<size_t>(a.size()));
}

bool same_node(const Node& a, const Node& b) {
  if (a.name != b.name || a.parent != b.parent || a.mesh != b.mesh || a.skin != b.skin) return false;
  if (!same_transform(a.local, b.local) || !same_vec(a.weights, b.weights)) return false;
  if (a.bvh_channels != b.bvh_channels) return false;
  if (a.matrix.has_value() != b.matrix.has_value()) return false;
  return !a.matrix || same_bits(a.matrix->data(), b.matrix->data(), 16);
}

bool same_primitive(const Primitive& a, const Primitive& b) {
  if (a.material != b.material || !same_vec(a.texcoords, b.texcoords) || !same_vec(a.colors, b.colors)) return false;
  if (!same_points(a.positions, b.positions) || !same_points(a.normals, b.normals) || !same_vec(a.indices, b.indices))
    return false;
  if (a.influences.per_vertex != b.influences.per_vertex || !same_vec(a.influences.joints, b.influences.joints) ||
      !same_vec(a.influences.weights, b.influences.weights))
    return false;
  if (a.targets.size() != b.targets.size()) return false;
  for (size_t t = 0; t < a.targets.size(); ++t) {
    const MorphTarget &x = a.targets[t], &y = b.targets[t];
    if (x.name != y.name || !same_vec(x.indices, y.indices) || !same_points(x.position_deltas, y.position_deltas) ||
        !same_points(x.normal_deltas, y.normal_deltas))
      return false;
  }
  return true;
}

bool same_mesh(const Mesh& a, const Mesh& b) {
  if (a.name != b.name || !same_vec(a.default_weights, b.default_weights) || a.primitives.size() != b.primitives.size())
    return false;
  for (size_t p = 0; p < a.primitives.size(); ++p)
    if (!same_primitive(a.primitives[p], b.primitives[p])) return false;
  return true;
}

bool same_skin(const Skin& a, const Skin& b) {
  if (a.name != b.name || a.joints != b.joints || a.skeleton != b.skeleton ||
      a.inverse_bind.size() != b.inverse_bind.size())
    return false;
  for (size_t k = 0; k < a.inverse_bind.size(); ++k)
    if (!same_bits(a.inverse_bind[k].data(), b.inverse_bind[k].data(), 16)) return false;
  return true;
}

bool same_track(const Track& x, const std::vector<int>& ja, const Track& y, const std::vector<int>& jb) {
  auto node = [](const std::vector<int>& map, int joint) {
    return joint >= 0 && static_cast<size_t>(joint) < map.size() ? map[joint] : -1;
  };
  return node(ja, x.target) == node(jb, y.target) && x.path == y.path && x.interpolation == y.interpolation &&
         x.width == y.width && same_vec(x.times, y.times) && same_vec(x.values, y.values);
}

bool same_clip(const Clip& a, const std::vector<int>& ja, const Clip& b, const std::vector<int>& jb) {
  if (a.name != b.name || a.tracks.size() != b.tracks.size() || a.sample_period != b.sample_period) return false;
  for (size_t t = 0; t < a.tracks.size(); ++t)
    if (!same_track(a.tracks[t], ja, b.tracks[t], jb)) return false;
  return true;
}

void attach_image_sources(Scene& scene) {
  const std::shared_ptr<const GltfSource> src = scene.gltf_source;
  const std::string file = scene.source;
  const auto list = src->json.find("images");
  if (list == src->json.end() || !list->is_array()) return;
  scene.images.resize(list->size());
  for (size_t i = 0; i < list->size(); ++i) {
    const nlohmann::json& im = (*list)[i];
    ImageSource& out = scene.images[i];
    if (!im.is_object()) continue;
    out.name = im.value("name", std::string());
    out.mime_type = im.value("mimeType", std::string());
    out.bytes = [src, file, i]() -> std::vector<unsigned char> {
      const std::string where = "images[" + std::to_string(i) + "]";
      const nlohmann::json& im = src->json.at("images").at(i);
      if (i < src->image_files.size() && !src->image_files[i].empty()) return read_file_bytes(src->image_files[i]);
      if (im.contains("bufferView") && im["bufferView"].is_number_unsigned()) {
        const size_t v = im["bufferView"].get<size_t>();
        const auto views = src->json.find("bufferViews");
        if (views == src->json.end() || !views->is_array() || v >= views->size() || !(*views)[v].is_object())
          throw InputError(file, where + ".bufferView", "not a bufferView of the file");
        const nlohmann::json& view = (*views)[v];
        const uint64_t b = view.value("buffer", uint64_t(UINT64_MAX)), off = view.value("byteOffset", uint64_t(0)),
                       len = view.value("byteLength", uint64_t(UINT64_MAX));
        if (b >= src->buffers.size() || len > src->buffers[b].size() || off > src->buffers[b].size() - len)
          throw InputError(file, where + ".bufferView", "lies outside its buffer");
        return {src->buffers[b].begin() + off, src->buffers[b].begin() + off + len};
      }
      if (im.contains("uri") && im["uri"].is_string()) {
        const std::string uri = im["uri"];
        const size_t comma = uri.find(',');
        if (uri.rfind("data:", 0) == 0 && comma != std::string::npos &&
            uri.substr(0, comma).find(";base64") != std::string::npos)
          return base64_decode(uri.substr(comma + 1), file, where + ".uri");
      }
      throw InputError(file, where, "has no bytes animkit can read (a bufferView, a base64 data URI or a file)");
    };
  }
}

std::shared_ptr<const GltfSource> make_gltf_source(const Scene& scene, nlohmann::json json,
                                                   std::vector<std::vector<unsigned char>> buffers,
                                                   std::vector<std::string> image_files) {
  auto s = std::make_shared<GltfSource>();
  s->json = std::move(json);
  s->buffers = std::move(buffers);
  s->image_files = std::move(image_files);
  s->nodes = scene.nodes;
  s->meshes = scene.meshes;
  s->skins = scene.skins;
  s->material_count = scene.materials.size();
  s->clips = scene.clips;
  s->springs = scene.springs;
  s->constraints = scene.constraints;
  s->node_of_joint = scene.node_of_joint;
  s->track_channels.resize(s->clips.size());
  const auto anims = s->json.find("animations");
  for (size_t k = 0; k < s->clips.size() && anims != s->json.end() && anims->is_array() && k < anims->size(); ++k) {
    const nlohmann::json& anim = (*anims)[k];
    const auto channels = anim.find("channels");
    if (channels == anim.end() || !channels->is_array()) continue;
    std::vector<size_t>& map = s->track_channels[k];
    for (size_t c = 0; c < channels->size(); ++c) {
      const nlohmann::json& ch = (*channels)[c];
      if (ch.is_object() && ch.contains("target") && ch["target"].is_object() && ch["target"].contains("node"))
        map.push_back(c);
    }
    if (map.size() != s->clips[k].tracks.size()) map.clear();  // not the reader's order: reuse nothing
  }
  return s;
}

}  // namespace animkit::detail
