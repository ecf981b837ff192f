// The parts of a glTF that animkit reads beside geometry and motion: materials (what drawing
// needs of them) and the BVH channel layouts kept in node extras (gltf_container.h).
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "animkit/core/error.h"
#include "animkit/io/gltf_container.h"

namespace animkit::detail {

namespace {
bool finite_float(double v) { return std::isfinite(v) && std::abs(v) <= std::numeric_limits<float>::max(); }
}  // namespace

void read_materials(const tinygltf::Model& m, const std::string& file, Scene& s) {
  s.materials.resize(m.materials.size());
  for (size_t i = 0; i < m.materials.size(); ++i) {
    const tinygltf::Material& gm = m.materials[i];
    Material& mat = s.materials[i];
    const std::string where = idx("materials", i) + ".pbrMetallicRoughness";
    mat.name = gm.name;
    const auto& pbr = gm.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() != 4)
      throw InputError(file, where + ".baseColorFactor", "must have 4 components");
    for (int c = 0; c < 4; ++c) {
      if (!finite_float(pbr.baseColorFactor[c]))
        throw InputError(file, where + ".baseColorFactor", "is not a finite single-precision number");
      mat.base_color[c] = static_cast<float>(pbr.baseColorFactor[c]);
    }
    if (!finite_float(pbr.metallicFactor) || !finite_float(pbr.roughnessFactor))
      throw InputError(file, where, "metallicFactor and roughnessFactor must be finite numbers");
    mat.metallic = static_cast<float>(pbr.metallicFactor);
    mat.roughness = static_cast<float>(pbr.roughnessFactor);
    mat.double_sided = gm.doubleSided;
    if (pbr.baseColorTexture.index >= 0) {
      if (static_cast<size_t>(pbr.baseColorTexture.index) >= m.textures.size())
        throw InputError(file, where + ".baseColorTexture.index",
                         "texture index " + std::to_string(pbr.baseColorTexture.index) + " out of range (the file has " +
                             std::to_string(m.textures.size()) + ")");
      mat.base_color_texture = pbr.baseColorTexture.index;
      mat.base_color_texcoord = pbr.baseColorTexture.texCoord;
    }
    const std::string alpha = gm.alphaMode.empty() ? "OPAQUE" : gm.alphaMode;
    if (alpha == "MASK")
      mat.alpha_mode = AlphaMode::Mask;
    else if (alpha == "BLEND")
      mat.alpha_mode = AlphaMode::Blend;
    else if (alpha != "OPAQUE")
      throw InputError(file, idx("materials", i) + ".alphaMode", "\"" + alpha.substr(0, 40) + "\" is not OPAQUE, MASK or BLEND");
    if (!finite_float(gm.alphaCutoff) || gm.alphaCutoff < 0)
      throw InputError(file, idx("materials", i) + ".alphaCutoff", "must be a finite number >= 0");
    mat.alpha_cutoff = static_cast<float>(gm.alphaCutoff);
  }
  s.textures.resize(m.textures.size());
  for (size_t i = 0; i < m.textures.size(); ++i) {
    const tinygltf::Texture& gt = m.textures[i];
    Texture& t = s.textures[i];
    if (gt.source >= 0 && static_cast<size_t>(gt.source) >= m.images.size())
      throw InputError(file, idx("textures", i) + ".source",
                       "image index " + std::to_string(gt.source) + " out of range (the file has " +
                           std::to_string(m.images.size()) + ")");
    t.image = gt.source;
    if (gt.sampler >= 0) {
      if (static_cast<size_t>(gt.sampler) >= m.samplers.size())
        throw InputError(file, idx("textures", i) + ".sampler",
                         "sampler index " + std::to_string(gt.sampler) + " out of range (the file has " +
                             std::to_string(m.samplers.size()) + ")");
      const tinygltf::Sampler& smp = m.samplers[gt.sampler];
      t.wrap_s = smp.wrapS;
      t.wrap_t = smp.wrapT;
      t.mag_filter = smp.magFilter;
      t.min_filter = smp.minFilter;
    }
  }
  for (size_t mi = 0; mi < m.meshes.size() && mi < s.meshes.size(); ++mi)
    for (size_t pi = 0; pi < m.meshes[mi].primitives.size() && pi < s.meshes[mi].primitives.size(); ++pi) {
      const int k = m.meshes[mi].primitives[pi].material;
      if (k >= 0 && static_cast<size_t>(k) >= m.materials.size())
        throw InputError(file, idx("meshes", mi) + ".primitives[" + std::to_string(pi) + "].material",
                         "material index " + std::to_string(k) + " out of range (the file has " +
                             std::to_string(m.materials.size()) + ")");
      s.meshes[mi].primitives[pi].material = k;
    }
}

void read_bvh_channels(const tinygltf::Model& m, const std::string& file, Scene& s) {
  static const std::set<std::string> names = {"Xposition", "Yposition", "Zposition",
                                              "Xrotation", "Yrotation", "Zrotation"};
  for (size_t i = 0; i < m.nodes.size() && i < s.nodes.size(); ++i) {
    const tinygltf::Value& ex = m.nodes[i].extras;
    if (!ex.IsObject() || !ex.Has("animkit_bvh_channels")) continue;
    const std::string where = idx("nodes", i) + ".extras.animkit_bvh_channels";
    const tinygltf::Value& v = ex.Get("animkit_bvh_channels");
    if (!v.IsString()) throw InputError(file, where, "must be a string of BVH channel names");
    std::istringstream in(v.Get<std::string>());
    std::set<std::string> seen;
    std::string token, layout;
    while (in >> token) {
      if (!names.count(token))
        throw InputError(file, where, "\"" + token.substr(0, 40) + "\" is not a BVH channel (Xposition ... Zrotation)");
      if (!seen.insert(token).second) throw InputError(file, where, "lists " + token + " twice");
      if (!layout.empty()) layout.push_back(' ');
      layout.append(token);
    }
    s.nodes[i].bvh_channels = layout;
  }
}

void read_clip_rates(const tinygltf::Model& m, Scene& s) {
  for (size_t k = 0; k < m.animations.size() && k < s.clips.size(); ++k) {
    const tinygltf::Value& ex = m.animations[k].extras;
    if (!ex.IsObject() || !ex.Has("animkit_frame_time") || !ex.Get("animkit_frame_time").IsNumber()) continue;
    const double period = ex.Get("animkit_frame_time").GetNumberAsDouble();
    Clip& clip = s.clips[k];
    if (!(period > 0) || !std::isfinite(period) || clip.tracks.empty()) continue;
    // Used only where the keys are that evenly spaced (an edited file keeps its own spacing).
    const std::vector<float>& t = clip.tracks[0].times;
    const double span = t.size() >= 2 ? double(t.back()) - t.front() : 0;
    if (t.size() >= 2 && std::abs((t.size() - 1) * period - span) <= 1e-4 * span + 1e-6) clip.sample_period = period;
  }
}

}  // namespace animkit::detail
