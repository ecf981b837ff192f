// Scene → glTF 2.0. A scene read from a glTF is written back over that file's own document:
// every node, mesh, skin and animation still equal to what was read keeps the source's JSON and
// bytes exactly, and so do the materials, textures, images, samplers, cameras, lights, extras and
// extensions animkit does not interpret; only what a verb changed is rewritten. A scene from
// elsewhere (BVH, OpenSim, the procedural character) is written the same way over an empty one.
#include <cmath>
#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/version.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/io/gltf.h"
#include "animkit/io/gltf_layout.h"
#include "animkit/io/gltf_source.h"
#include "animkit/io/gltf_spring_bones.h"

namespace animkit {
namespace {

using json = nlohmann::json;
using detail::GltfLayout;

constexpr int kUShort = 5123, kUInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

std::string at(const char* what, size_t i) { return std::string(what) + "[" + std::to_string(i) + "]"; }

json& array_member(json& obj, const char* key) {
  if (!obj.contains(key) || !obj[key].is_array()) obj[key] = json::array();
  return obj[key];
}
json& object_member(json& obj, const char* key) {
  if (!obj.contains(key) || !obj[key].is_object()) obj[key] = json::object();
  return obj[key];
}
void set_or_erase(json& obj, const char* key, const std::string& value) {
  if (value.empty())
    obj.erase(key);
  else
    obj[key] = value;
}
void set_or_erase(json& obj, const char* key, int index) {
  if (index < 0)
    obj.erase(key);
  else
    obj[key] = index;
}

class Exporter {
 public:
  Exporter(const Scene& scene, const GltfSource* src, const std::string& path)
      : s_(scene), src_(src), path_(path), doc_(src ? src->json : json::object()),
        layout_(doc_, src, scene.source, path) {}

  void run() {
    json& asset = object_member(doc_, "asset");
    asset["version"] = "2.0";
    asset["generator"] = std::string("animkit ") + version_string;
    nodes();
    materials();
    meshes();
    skins();
    animations();
    springs();
    constraints();
    images();
    layout_.check_source_floats();
    layout_.drop_unreferenced();
    layout_.write();
  }

 private:
  size_t n0() const { return src_ ? src_->nodes.size() : 0; }

  // ---- nodes ---------------------------------------------------------------------------------
  // `was`: the node as read, whose unchanged parts keep the source's numbers (written in
  // double, and a rotation as the file had it before the reader normalised it).
  void write_transform(json& jn, const Node& n, const Node* was, size_t i) {
    auto finite = [&](const float* p, int count) {
      for (int k = 0; k < count; ++k)
        if (!std::isfinite(p[k]))
          throw InputError(path_, at("nodes", i),
                           "a transform is not finite (the input's numbers overflow); nothing was written");
      return std::vector<double>(p, p + count);
    };
    const bool form_kept = was && was->matrix.has_value() == n.matrix.has_value();
    if (n.matrix) {
      if (form_kept && *was->matrix == *n.matrix) return;
      for (const char* k : {"translation", "rotation", "scale"}) jn.erase(k);
      jn["matrix"] = finite(n.matrix->data(), 16);
      return;
    }
    jn.erase("matrix");
    const Transform& t = n.local;
    const Transform* w = form_kept ? &was->local : nullptr;
    if (!w || t.translation != w->translation) {
      jn.erase("translation");
      if (!t.translation.isZero(0)) jn["translation"] = finite(t.translation.data(), 3);
    }
    if (!w || t.rotation.coeffs() != w->rotation.coeffs()) {
      jn.erase("rotation");
      if (!t.rotation.coeffs().isApprox(Quat::Identity().coeffs(), 0))
        jn["rotation"] = finite(t.rotation.coeffs().data(), 4);  // x, y, z, w as glTF
    }
    if (!w || t.scale != w->scale) {
      jn.erase("scale");
      if (!t.scale.isOnes(0)) jn["scale"] = finite(t.scale.data(), 3);
    }
  }

  void write_node(json& jn, const Node& n, const Node* was, size_t i) {
    if (!was || n.name != was->name) set_or_erase(jn, "name", n.name);
    write_transform(jn, n, was, i);
    if (!was || n.mesh != was->mesh) set_or_erase(jn, "mesh", n.mesh);
    if (!was || n.skin != was->skin) set_or_erase(jn, "skin", n.skin);
    if (!was || n.bvh_channels != was->bvh_channels) {
      if (!n.bvh_channels.empty())
        object_member(jn, "extras")["animkit_bvh_channels"] = n.bvh_channels;
      else if (jn.contains("extras") && jn["extras"].is_object())
        jn["extras"].erase("animkit_bvh_channels");
    }
    if (was && n.weights == was->weights) return;
    if (n.weights.empty())
      jn.erase("weights");
    else
      jn["weights"] = std::vector<double>(n.weights.begin(), n.weights.end());
  }

  void nodes() {
    if (s_.nodes.empty() && !doc_.contains("nodes")) return;
    json& list = array_member(doc_, "nodes");
    for (size_t i = 0; i < s_.nodes.size(); ++i) {
      if (i < n0()) {
        if (!detail::same_node(s_.nodes[i], src_->nodes[i])) write_node(list[i], s_.nodes[i], &src_->nodes[i], i);
        continue;
      }
      json jn = json::object();
      write_node(jn, s_.nodes[i], nullptr, i);
      list.push_back(std::move(jn));
    }
    // New nodes hang under their parents (the source's keep their children as written).
    std::vector<int> new_roots;
    for (size_t i = n0(); i < s_.nodes.size(); ++i) {
      const int p = s_.nodes[i].parent;
      if (p < 0)
        new_roots.push_back(static_cast<int>(i));
      else
        array_member(list[p], "children").push_back(i);
    }
    if (!new_roots.empty() || !src_) {
      json& scenes = array_member(doc_, "scenes");
      size_t def = doc_.contains("scene") && doc_["scene"].is_number_integer() && doc_["scene"].get<int64_t>() >= 0
                       ? doc_["scene"].get<size_t>()
                       : 0;
      if (def >= scenes.size()) {
        def = scenes.size();
        scenes.push_back(json::object());
      }
      if (!scenes[def].is_object()) scenes[def] = json::object();
      for (int r : new_roots) array_member(scenes[def], "nodes").push_back(r);
      doc_["scene"] = def;
    }
    // Cage rigs live in node extras, beside whatever else the extras hold.
    std::vector<bool> bound(s_.nodes.size(), false);
    for (const CageBinding& b : s_.cages) {
      bound.at(b.node) = true;
      json& extras = object_member(list[b.node], "extras");
      extras["animkit_cage"] = {{"cage", b.cage_node}, {"method", to_string(b.method)}};
    }
    for (size_t i = 0; i < n0(); ++i)
      if (!bound[i] && list[i].contains("extras") && list[i]["extras"].is_object())
        list[i]["extras"].erase("animkit_cage");
  }

  // ---- meshes --------------------------------------------------------------------------------
  int positions(const Points& p, bool bounds) {
    return layout_.add_floats(p.data(), static_cast<size_t>(p.rows()), 3, "VEC3", kArrayBuffer, bounds);
  }

  void write_influences(json& attrs, const Primitive& p) {
    const int K = p.influences.per_vertex;
    const size_t nv = p.vertex_count();
    for (int set = 0; K && set < K / 4; ++set) {
      std::vector<uint16_t> j(nv * 4);
      std::vector<float> w(nv * 4);
      for (size_t v = 0; v < nv; ++v)
        for (int c = 0; c < 4; ++c) {
          w[v * 4 + c] = p.influences.weights[v * K + set * 4 + c];
          // Unused slots point at joint 0 with weight 0, as the validator expects.
          j[v * 4 + c] = w[v * 4 + c] > 0 ? p.influences.joints[v * K + set * 4 + c] : 0;
        }
      attrs["JOINTS_" + std::to_string(set)] =
          layout_.add_accessor(j.data(), j.size() * 2, nv, kUShort, "VEC4", kArrayBuffer);
      attrs["WEIGHTS_" + std::to_string(set)] = layout_.add_floats(w.data(), nv, 4, "VEC4", kArrayBuffer, false);
    }
  }

  void write_targets(json& jp, const Primitive& p) {
    jp.erase("targets");
    if (p.targets.empty()) return;
    const size_t nv = p.vertex_count();
    json& targets = array_member(jp, "targets");
    for (const MorphTarget& t : p.targets) {
      // Dense deltas: glTF morph targets address every vertex (sparse accessors would too, but
      // not every consumer reads them).
      Points dp = Points::Zero(nv, 3), dn;
      if (t.normal_deltas.rows()) dn = Points::Zero(nv, 3);
      for (size_t k = 0; k < t.indices.size(); ++k) {
        dp.row(t.indices[k]) = t.position_deltas.row(k);
        if (dn.rows()) dn.row(t.indices[k]) = t.normal_deltas.row(k);
      }
      json jt = {{"POSITION", positions(dp, true)}};
      if (dn.rows() && p.normals.rows()) jt["NORMAL"] = positions(dn, false);
      targets.push_back(std::move(jt));
    }
  }

  void write_indices(json& jp, const Primitive& p) {
    if (p.indices.empty()) {
      jp.erase("indices");
      return;
    }
    jp["indices"] = layout_.add_accessor(p.indices.data(), p.indices.size() * 4, p.indices.size(), kUInt, "SCALAR",
                                         kElementArrayBuffer);
    jp.erase("mode");  // triangles, the default: animkit keeps strips and fans as triangle lists
  }

  void write_surface_attributes(json& attrs, const Primitive& p) {
    const size_t nv = p.vertex_count();
    attrs.erase("TEXCOORD_0");
    attrs.erase("COLOR_0");
    if (p.texcoords.size() == 2 * nv && nv)
      attrs["TEXCOORD_0"] = layout_.add_floats(p.texcoords.data(), nv, 2, "VEC2", kArrayBuffer, false);
    if (p.colors.size() == 4 * nv && nv)
      attrs["COLOR_0"] = layout_.add_floats(p.colors.data(), nv, 4, "VEC4", kArrayBuffer, false);
  }

  json new_primitive(const Primitive& p) {
    json jp = json::object();
    if (p.material >= 0) jp["material"] = p.material;
    json& attrs = object_member(jp, "attributes");
    attrs["POSITION"] = positions(p.positions, true);
    if (p.normals.rows()) attrs["NORMAL"] = positions(p.normals, false);
    write_surface_attributes(attrs, p);
    write_influences(attrs, p);
    write_indices(jp, p);
    write_targets(jp, p);
    return jp;
  }

  // Only the parts that differ are rewritten; TEXCOORD_n, COLOR_n, TANGENT, custom attributes
  // and the material stay, unless the vertex count changed under them.
  void patch_primitive(json& jp, const Primitive& p, const Primitive& was, const std::string& where) {
    if (p.material != was.material) set_or_erase(jp, "material", p.material);
    json& attrs = object_member(jp, "attributes");
    const bool recount = p.vertex_count() != was.vertex_count();
    if (recount) {
      std::string dropped;
      for (auto it = attrs.begin(); it != attrs.end();) {
        const std::string k = it.key();
        if (k == "POSITION" || k == "NORMAL" || k.rfind("JOINTS_", 0) == 0 || k.rfind("WEIGHTS_", 0) == 0) {
          ++it;
          continue;
        }
        dropped += (dropped.empty() ? "" : ", ") + k;
        it = attrs.erase(it);
      }
      if (!dropped.empty())
        warn(path_ + ": " + where + ": the vertex count changed, so its " + dropped + " could not be kept");
    }
    if (recount || !detail::same_points(p.positions, was.positions)) attrs["POSITION"] = positions(p.positions, true);
    if (recount || !detail::same_points(p.normals, was.normals)) {
      if (p.normals.rows())
        attrs["NORMAL"] = positions(p.normals, false);
      else
        attrs.erase("NORMAL");
    }
    if (recount || p.influences.per_vertex != was.influences.per_vertex ||
        p.influences.joints != was.influences.joints || p.influences.weights != was.influences.weights) {
      for (auto it = attrs.begin(); it != attrs.end();) {
        const std::string k = it.key();
        it = k.rfind("JOINTS_", 0) == 0 || k.rfind("WEIGHTS_", 0) == 0 ? attrs.erase(it) : std::next(it);
      }
      write_influences(attrs, p);
    }
    if (recount || p.texcoords != was.texcoords || p.colors != was.colors) write_surface_attributes(attrs, p);
    if (recount || p.indices != was.indices) write_indices(jp, p);
    Primitive targets_only_now, targets_only_was;
    targets_only_now.targets = p.targets;
    targets_only_was.targets = was.targets;
    if (recount || !detail::same_primitive(targets_only_now, targets_only_was)) write_targets(jp, p);
  }

  void write_mesh_level(json& jm, const Mesh& mesh) {
    set_or_erase(jm, "name", mesh.name);
    jm.erase("weights");
    if (!mesh.target_count()) return;
    jm["weights"] = std::vector<double>(mesh.default_weights.begin(), mesh.default_weights.end());
    json names = json::array();
    for (const MorphTarget& t : mesh.primitives[0].targets) names.push_back(t.name);
    object_member(jm, "extras")["targetNames"] = std::move(names);
  }

  void meshes() {
    const size_t m0 = src_ ? src_->meshes.size() : 0;
    if (s_.meshes.empty() && !doc_.contains("meshes")) return;
    json& list = array_member(doc_, "meshes");
    for (size_t mi = 0; mi < s_.meshes.size(); ++mi) {
      const Mesh& mesh = s_.meshes[mi];
      if (mi < m0 && detail::same_mesh(mesh, src_->meshes[mi])) continue;
      if (mi >= m0) {
        json jm = json::object();
        for (const Primitive& p : mesh.primitives) array_member(jm, "primitives").push_back(new_primitive(p));
        write_mesh_level(jm, mesh);
        list.push_back(std::move(jm));
        continue;
      }
      json& jm = list[mi];
      const Mesh& was = src_->meshes[mi];
      if (mesh.primitives.size() != was.primitives.size()) {
        warn(path_ + ": " + at("meshes", mi) +
             ": its primitives were replaced, so their materials and other attributes could not be kept");
        json prims = json::array();
        for (const Primitive& p : mesh.primitives) prims.push_back(new_primitive(p));
        jm["primitives"] = std::move(prims);
      } else {
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi)
          if (!detail::same_primitive(mesh.primitives[pi], was.primitives[pi]))
            patch_primitive(jm["primitives"][pi], mesh.primitives[pi], was.primitives[pi],
                            at("meshes", mi) + ".primitives[" + std::to_string(pi) + "]");
      }
      if (mesh.name != was.name || mesh.default_weights != was.default_weights ||
          mesh.target_count() != was.target_count())
        write_mesh_level(jm, mesh);
    }
  }

  // Materials read are never changed (their JSON stays as it was); those added are written.
  void materials() {
    const size_t k0 = src_ ? src_->material_count : 0;
    if (s_.materials.size() <= k0) return;
    json& list = array_member(doc_, "materials");
    for (size_t k = k0; k < s_.materials.size(); ++k) {
      const Material& m = s_.materials[k];
      for (float c : m.base_color)
        if (!std::isfinite(c)) throw InputError(path_, at("materials", k), "a colour is not finite");
      json jm = {{"pbrMetallicRoughness",
                  {{"baseColorFactor", std::vector<double>(m.base_color.data(), m.base_color.data() + 4)},
                   {"metallicFactor", m.metallic},
                   {"roughnessFactor", m.roughness}}}};
      if (m.base_color_texture >= 0)
        jm["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", m.base_color_texture},
                                                          {"texCoord", m.base_color_texcoord}};
      if (m.alpha_mode != AlphaMode::Opaque) jm["alphaMode"] = m.alpha_mode == AlphaMode::Mask ? "MASK" : "BLEND";
      if (m.alpha_mode == AlphaMode::Mask) jm["alphaCutoff"] = m.alpha_cutoff;
      if (!m.name.empty()) jm["name"] = m.name;
      if (m.double_sided) jm["doubleSided"] = true;
      list.push_back(std::move(jm));
    }
  }

  // ---- skins ---------------------------------------------------------------------------------
  void write_skin(json& js, const Skin& skin) {
    set_or_erase(js, "name", skin.name);
    js["joints"] = skin.joints;
    set_or_erase(js, "skeleton", skin.skeleton);
    std::vector<float> ibm(16 * skin.inverse_bind.size());
    for (size_t k = 0; k < skin.inverse_bind.size(); ++k) {
      Mat4 a = skin.inverse_bind[k];
      a.row(3) << 0, 0, 0, 1;  // exactly affine, as the validator requires
      std::memcpy(&ibm[16 * k], a.data(), 16 * sizeof(float));
    }
    js["inverseBindMatrices"] = layout_.add_floats(ibm.data(), skin.inverse_bind.size(), 16, "MAT4", 0, false);
  }

  void skins() {
    const size_t s0 = src_ ? src_->skins.size() : 0;
    if (s_.skins.empty() && !doc_.contains("skins")) return;
    json& list = array_member(doc_, "skins");
    for (size_t si = 0; si < s_.skins.size(); ++si) {
      if (si < s0 && detail::same_skin(s_.skins[si], src_->skins[si])) continue;
      if (si >= s0) list.push_back(json::object());
      write_skin(list[si], s_.skins[si]);
    }
  }

  // ---- animations ----------------------------------------------------------------------------
  // Tracks sampled at the same times (a BVH's, a solved take's) share one input accessor.
  int times_accessor(const std::vector<float>& t) {
    for (const auto& [times, accessor] : inputs_)
      if (*times == t) return accessor;
    const int a = layout_.add_floats(t.data(), t.size(), 1, "SCALAR", 0, true);
    inputs_.emplace_back(&t, a);
    return a;
  }

  // A clip that changed keeps what of its source animation it can: its name, extras and
  // extensions, the samplers and channels of unchanged tracks, the input accessor of a track
  // whose times did not change, and the channels the reader skipped (those without target.node).
  json write_animation(const Clip& clip, size_t k) {
    const bool had = src_ && k < src_->clips.size() && !src_->track_channels[k].empty();
    const Clip* was = had ? &src_->clips[k] : nullptr;
    const json* src_anim = had ? &src_->json.at("animations").at(k) : nullptr;
    json ja = src_anim ? *src_anim : json::object();
    static const json no_list = json::array();
    auto list_of = [&](const char* key) -> const json& {
      return src_anim && src_anim->contains(key) && (*src_anim)[key].is_array() ? (*src_anim)[key] : no_list;
    };
    const json& src_samplers = list_of("samplers");
    const json& src_channels = list_of("channels");
    if (!was || clip.name != was->name) ja["name"] = clip.name;
    // A BVH's frame time, exactly (float key times cannot give it back to the digit).
    if (clip.sample_period > 0 && std::isfinite(clip.sample_period))
      object_member(ja, "extras")["animkit_frame_time"] = clip.sample_period;
    else if (ja.contains("extras") && ja["extras"].is_object())
      ja["extras"].erase("animkit_frame_time");
    json samplers = json::array(), channels = json::array();
    auto source_sampler = [&](const json& ch) -> const json* {
      const json* idx = ch.contains("sampler") ? &ch["sampler"] : nullptr;
      if (!idx || !idx->is_number_integer() || idx->get<int64_t>() < 0 ||
          idx->get<size_t>() >= src_samplers.size())
        return nullptr;
      return &src_samplers[idx->get<size_t>()];
    };
    inputs_.clear();
    for (size_t t = 0; t < clip.tracks.size(); ++t) {
      const Track& tr = clip.tracks[t];
      const Track* old = was && t < was->tracks.size() ? &was->tracks[t] : nullptr;
      const json* old_channel = old ? &src_channels[src_->track_channels[k][t]] : nullptr;
      const json* old_sampler = old_channel ? source_sampler(*old_channel) : nullptr;
      if (old_sampler && detail::same_track(tr, s_.node_of_joint, *old, src_->node_of_joint)) {
        json ch = *old_channel;
        ch["sampler"] = samplers.size();
        samplers.push_back(*old_sampler);
        channels.push_back(std::move(ch));
        continue;
      }
      const bool weights = tr.path == TrackPath::Weights;
      const int comps = weights ? 1 : tr.width;
      const char* type = weights ? "SCALAR" : tr.width == 4 ? "VEC4" : "VEC3";
      json smp = old_sampler ? *old_sampler : json::object();
      if (old_sampler && old->times == tr.times && old_sampler->contains("input") &&
          (*old_sampler)["input"].is_number_integer())
        smp["input"] = (*old_sampler)["input"];  // the same key times: the source's accessor
      else
        smp["input"] = times_accessor(tr.times);
      smp["output"] = layout_.add_floats(tr.values.data(), tr.values.size() / comps, comps, type, 0, false);
      if (!old_sampler || tr.interpolation != old->interpolation) smp["interpolation"] = to_string(tr.interpolation);
      const int node = s_.node_of_joint.at(tr.target);
      if (s_.nodes[node].matrix && tr.path != TrackPath::Weights)
        throw InputError(path_, at("animations", k) + ".channels[" + std::to_string(channels.size()) + "]",
                         "would animate node " + std::to_string(node) +
                             ", which is given by a matrix (glTF forbids this); nothing was written");
      const bool same_target = old_channel && old && tr.path == old->path && node == src_->node_of_joint.at(old->target);
      json ch = same_target ? *old_channel : json::object();
      ch["sampler"] = samplers.size();
      ch["target"] = same_target ? (*old_channel)["target"] : json::object();
      ch["target"]["node"] = node;
      ch["target"]["path"] = to_string(tr.path);
      samplers.push_back(std::move(smp));
      channels.push_back(std::move(ch));
    }
    if (had)  // the channels animkit does not read (KHR_animation_pointer's, say) stay
      for (size_t c = 0; c < src_channels.size(); ++c) {
        const json& ch = src_channels[c];
        const bool is_track = std::find(src_->track_channels[k].begin(), src_->track_channels[k].end(), c) !=
                              src_->track_channels[k].end();
        const json* smp = source_sampler(ch);
        if (is_track || !smp) continue;
        json copy = ch;
        copy["sampler"] = samplers.size();
        samplers.push_back(*smp);
        channels.push_back(std::move(copy));
      }
    ja["samplers"] = std::move(samplers);
    ja["channels"] = std::move(channels);
    return ja;
  }

  void animations() {
    const size_t c0 = src_ ? src_->clips.size() : 0;
    json out = json::array();
    for (size_t k = 0; k < s_.clips.size(); ++k) {
      if (k < c0 && detail::same_clip(s_.clips[k], s_.node_of_joint, src_->clips[k], src_->node_of_joint))
        out.push_back(src_->json.at("animations").at(k));
      else
        out.push_back(write_animation(s_.clips[k], k));
    }
    if (out.empty())
      doc_.erase("animations");
    else
      doc_["animations"] = std::move(out);
  }

  // ---- spring bones (VRMC_springBone) ---------------------------------------------------------
  // Unchanged since reading: the file's extension stays as it was, byte for byte in its JSON.
  void springs() {
    if (src_ ? s_.springs == src_->springs : s_.springs.empty()) return;
    json& exts = object_member(doc_, "extensions");
    if (s_.springs.empty())
      exts.erase("VRMC_springBone");
    else
      exts["VRMC_springBone"] = detail::spring_bones_json(s_.springs);
    if (exts.empty()) doc_.erase("extensions");
    list_extension("VRMC_springBone", !s_.springs.empty());
  }

  // `name` in extensionsUsed or not.
  void list_extension(const char* name, bool in_use) {
    json& used = array_member(doc_, "extensionsUsed");
    const auto listed = std::find(used.begin(), used.end(), json(name));
    if (!in_use && listed != used.end()) used.erase(listed);
    if (in_use && listed == used.end()) used.push_back(name);
    if (used.empty()) doc_.erase("extensionsUsed");
  }

  // ---- node constraints (VRMC_node_constraint) -----------------------------------------------
  void constraints() {
    if (src_ ? s_.constraints == src_->constraints : s_.constraints.empty()) return;
    json& nodes = array_member(doc_, "nodes");
    // The constraints read are replaced (one the reader left alone, of another specVersion, stays).
    if (src_)
      for (const NodeConstraint& c : src_->constraints)
        if (c.node >= 0 && static_cast<size_t>(c.node) < nodes.size() && nodes[c.node].contains("extensions")) {
          json& e = nodes[c.node]["extensions"];
          e.erase("VRMC_node_constraint");
          if (e.empty()) nodes[c.node].erase("extensions");
        }
    bool any = false;
    for (const NodeConstraint& c : s_.constraints)
      if (c.node >= 0 && static_cast<size_t>(c.node) < nodes.size()) {
        object_member(nodes[c.node], "extensions")["VRMC_node_constraint"] = detail::node_constraint_json(c);
        any = true;
      }
    for (const json& n : nodes)
      any = any || (n.is_object() && n.contains("extensions") && n["extensions"].is_object() &&
                    n["extensions"].contains("VRMC_node_constraint"));
    list_extension("VRMC_node_constraint", any);
  }

  // ---- images --------------------------------------------------------------------------------
  // An image the source named by a file is embedded, so that the output stands on its own
  // wherever it is written (data: URIs and bufferViews are already inside).
  static std::string mime_of(const std::vector<unsigned char>& b) {
    auto starts = [&](const char* magic, size_t n, size_t at = 0) {
      return b.size() >= at + n && std::memcmp(b.data() + at, magic, n) == 0;
    };
    if (starts("\x89PNG", 4)) return "image/png";
    if (starts("\xFF\xD8\xFF", 3)) return "image/jpeg";
    if (starts("RIFF", 4) && starts("WEBP", 4, 8)) return "image/webp";
    if (starts("\xABKTX 20\xBB", 8)) return "image/ktx2";
    return "";
  }

  void images() {
    if (!src_ || !doc_.contains("images") || !doc_["images"].is_array()) return;
    json& list = doc_["images"];
    for (size_t i = 0; i < list.size() && i < src_->image_files.size(); ++i) {
      const std::string& file = src_->image_files[i];
      if (file.empty() || !list[i].is_object()) continue;
      std::vector<unsigned char> bytes = read_file_bytes(file);
      const std::string mime = mime_of(bytes);
      if (mime.empty()) {
        warn(path_ + ": " + at("images", i) + ": \"" + file +
             "\" is not a PNG, JPEG, WebP or KTX2 image; the output names it as the input did");
        continue;
      }
      list[i].erase("uri");
      list[i]["mimeType"] = mime;
      list[i]["bufferView"] = layout_.add_view(std::move(bytes), 0);
    }
  }

  const Scene& s_;
  const GltfSource* src_;
  std::string path_;
  json doc_;
  GltfLayout layout_;
  std::vector<std::pair<const std::vector<float>*, int>> inputs_;
};

// The source is written over only when the scene still has its nodes, meshes and skins at their
// indices (verbs edit them in place or add after them).
const GltfSource* usable_source(const Scene& scene, const std::string& path) {
  const GltfSource* src = scene.gltf_source.get();
  if (!src) return nullptr;
  bool ok = src->nodes.size() <= scene.nodes.size() && src->meshes.size() <= scene.meshes.size() &&
            src->skins.size() <= scene.skins.size() && src->json.is_object();
  for (size_t i = 0; ok && i < src->nodes.size(); ++i) ok = scene.nodes[i].parent == src->nodes[i].parent;
  if (!ok)
    warn(path + ": the node hierarchy is no longer the one read from " + scene.source +
         "; written from the scene alone (its materials, textures and other parts animkit does not model are "
         "dropped)");
  return ok ? src : nullptr;
}

}  // namespace

void save_gltf(const Scene& scene, const std::string& path) {
  const std::string ext = file_extension(path);
  if (ext != ".glb" && ext != ".gltf" && ext != ".vrm")
    throw InputError(path, "", "glTF output must end in .glb, .gltf or .vrm (a GLB)");
  Exporter(scene, usable_source(scene, path), path).run();
}

}  // namespace animkit
