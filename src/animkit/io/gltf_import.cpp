#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/limits.h"
#include "animkit/core/text.h"
#include "animkit/deform/blend_shapes.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/io/gltf.h"
#include "animkit/io/gltf_container.h"
#include "animkit/io/gltf_reader.h"
#include "animkit/io/gltf_source.h"
#include "animkit/io/gltf_spring_bones.h"

namespace animkit {
namespace {

using tinygltf::Model;

using detail::idx;
using detail::fits_float;
using detail::Reader;


Transform node_trs(const tinygltf::Node& n) {
  Transform t;
  if (n.translation.size() == 3) t.translation = Vec3(n.translation[0], n.translation[1], n.translation[2]);
  if (n.rotation.size() == 4)
    t.rotation = Quat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized();
  if (n.scale.size() == 3) t.scale = Vec3(n.scale[0], n.scale[1], n.scale[2]);
  return t;
}

void read_nodes(const Model& m, const Reader& r, Scene& s) {
  const size_t n = m.nodes.size();
  s.nodes.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const tinygltf::Node& gn = m.nodes[i];
    Node& node = s.nodes[i];
    node.name = gn.name;
    const std::string where = idx("nodes", i);
    if (gn.matrix.size() == 16) {
      Mat4 mat;
      for (int k = 0; k < 16; ++k) {
        if (!fits_float(gn.matrix[k]))
          r.fail(where + ".matrix", "element " + std::to_string(k) + " is not a finite single-precision number");
        mat.data()[k] = static_cast<float>(gn.matrix[k]);
      }
      node.matrix = mat;
      node.local = Transform::from_matrix(mat);
    } else {
      for (double v : gn.translation)
        if (!fits_float(v)) r.fail(where + ".translation", "is not a finite single-precision number");
      for (double v : gn.rotation)
        if (!fits_float(v)) r.fail(where + ".rotation", "is not a finite single-precision number");
      for (double v : gn.scale)
        if (!fits_float(v)) r.fail(where + ".scale", "is not a finite single-precision number");
      node.local = node_trs(gn);
    }
    if (gn.mesh >= 0 && static_cast<size_t>(gn.mesh) >= m.meshes.size())
      r.fail(where + ".mesh", "mesh index " + std::to_string(gn.mesh) + " out of range");
    if (gn.skin >= 0 && static_cast<size_t>(gn.skin) >= m.skins.size())
      r.fail(where + ".skin", "skin index " + std::to_string(gn.skin) + " out of range");
    node.mesh = gn.mesh;
    node.skin = gn.skin;
    for (double v : gn.weights)
      if (!fits_float(v)) r.fail(where + ".weights", "is not a finite single-precision number");
    node.weights.assign(gn.weights.begin(), gn.weights.end());
  }
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < m.nodes[i].children.size(); ++c) {
      const int ch = m.nodes[i].children[c];
      const std::string where = idx("nodes", i) + ".children[" + std::to_string(c) + "]";
      if (ch < 0 || static_cast<size_t>(ch) >= n) r.fail(where, "node index " + std::to_string(ch) + " out of range");
      if (static_cast<size_t>(ch) == i) r.fail(where, "a node cannot be its own child");
      if (parent[ch] >= 0)
        r.fail(where, "node " + std::to_string(ch) + " already has parent " + std::to_string(parent[ch]));
      parent[ch] = static_cast<int>(i);
    }
  for (size_t i = 0; i < n; ++i) s.nodes[i].parent = parent[i];
}

std::vector<uint32_t> triangle_indices(const tinygltf::Primitive& p, const Reader& r, size_t vertex_count,
                                       const std::string& where) {
  std::vector<uint32_t> idxs;
  if (p.indices >= 0) {
    const std::vector<double> d = r.read(p.indices, where + ".indices", 1);
    idxs.reserve(d.size());
    for (size_t k = 0; k < d.size(); ++k) {
      if (d[k] < 0 || d[k] >= static_cast<double>(vertex_count))
        r.fail(where + ".indices", "index " + std::to_string(static_cast<long long>(d[k])) + " at position " +
                                       std::to_string(k) + " is outside the " + std::to_string(vertex_count) +
                                       " vertices");
      idxs.push_back(static_cast<uint32_t>(d[k]));
    }
  } else {
    idxs.resize(vertex_count);
    for (size_t k = 0; k < vertex_count; ++k) idxs[k] = static_cast<uint32_t>(k);
  }
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  std::vector<uint32_t> tris;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    tris.assign(idxs.begin(), idxs.end() - idxs.size() % 3);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t k = 2; k < idxs.size(); ++k) {
      if (k % 2 == 0)
        tris.insert(tris.end(), {idxs[k - 2], idxs[k - 1], idxs[k]});
      else
        tris.insert(tris.end(), {idxs[k - 1], idxs[k - 2], idxs[k]});
    }
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t k = 2; k < idxs.size(); ++k) tris.insert(tris.end(), {idxs[0], idxs[k - 1], idxs[k]});
  }  // points and lines: no triangles, the vertices are still posed
  return tris;
}

struct WeightReport {
  size_t renormalised = 0;
  std::string first_where;
};

void read_influences(const tinygltf::Primitive& gp, const Reader& r, size_t nv, const std::string& where,
                     Primitive& prim, WeightReport& report) {
  int sets = 0;
  while (gp.attributes.count("JOINTS_" + std::to_string(sets)) &&
         gp.attributes.count("WEIGHTS_" + std::to_string(sets)))
    ++sets;
  if (sets == 0) return;
  prim.influences.per_vertex = 4 * sets;
  const int K = 4 * sets;
  prim.influences.joints.assign(nv * K, 0);
  prim.influences.weights.assign(nv * K, 0.0f);
  for (int s = 0; s < sets; ++s) {
    const std::string jn = "JOINTS_" + std::to_string(s), wn = "WEIGHTS_" + std::to_string(s);
    const int ja = gp.attributes.at(jn), wa = gp.attributes.at(wn);
    const std::vector<double> J = r.read(ja, where + ".attributes." + jn, 4);
    const std::vector<double> W = r.read(wa, where + ".attributes." + wn, 4);
    if (J.size() != nv * 4)
      r.fail(where + ".attributes." + jn,
             "has " + std::to_string(J.size() / 4) + " elements, POSITION has " + std::to_string(nv));
    if (W.size() != nv * 4)
      r.fail(where + ".attributes." + wn,
             "has " + std::to_string(W.size() / 4) + " elements, POSITION has " + std::to_string(nv));
    for (size_t v = 0; v < nv; ++v)
      for (int c = 0; c < 4; ++c) {
        const double j = J[v * 4 + c], w = W[v * 4 + c];
        if (!(j >= 0 && j <= 65535))
          r.fail(where + ".attributes." + jn, "vertex " + std::to_string(v) + " has joint index " + std::to_string(j));
        if (!std::isfinite(w) || w < 0)
          r.fail(where + ".attributes." + wn, "vertex " + std::to_string(v) + " has weight " + std::to_string(w) +
                                                  " (weights must be finite and non-negative)");
        prim.influences.joints[v * K + s * 4 + c] = static_cast<uint16_t>(j);
        prim.influences.weights[v * K + s * 4 + c] = static_cast<float>(w);
      }
  }
  // glTF: weights SHOULD sum to 1 (validator tolerance 2e-7 per non-zero weight). Renormalise
  // anything further off, and say so once per file.
  for (size_t v = 0; v < nv; ++v) {
    float* w = &prim.influences.weights[v * K];
    double sum = 0;
    int nonzero = 0;
    for (int k = 0; k < K; ++k) {
      sum += w[k];
      nonzero += w[k] != 0;
    }
    if (std::abs(sum - 1.0) <= 2e-6 * std::max(1, nonzero)) continue;
    if (report.renormalised++ == 0)
      report.first_where = where + " vertex " + std::to_string(v) + " (sum " + std::to_string(sum) + ")";
    if (sum > 0) {
      for (int k = 0; k < K; ++k) w[k] = static_cast<float>(w[k] / sum);
    } else {
      w[0] = 1.0f;  // no weight at all: follow the first listed joint rather than collapse to the origin
    }
  }
}

void read_meshes(const Model& m, const Reader& r, Scene& s, WeightReport& report) {
  s.meshes.resize(m.meshes.size());
  for (size_t mi = 0; mi < m.meshes.size(); ++mi) {
    const tinygltf::Mesh& gm = m.meshes[mi];
    Mesh& mesh = s.meshes[mi];
    mesh.name = gm.name;
    size_t ntargets = gm.primitives.empty() ? 0 : gm.primitives[0].targets.size();
    std::vector<std::string> target_names;
    if (gm.extras.Has("targetNames") && gm.extras.Get("targetNames").IsArray()) {
      const auto& tn = gm.extras.Get("targetNames");
      for (size_t k = 0; k < tn.ArrayLen(); ++k)
        target_names.push_back(tn.Get(static_cast<int>(k)).IsString() ? tn.Get(static_cast<int>(k)).Get<std::string>()
                                                                      : "");
    }
    for (size_t pi = 0; pi < gm.primitives.size(); ++pi) {
      const tinygltf::Primitive& gp = gm.primitives[pi];
      const std::string where = idx("meshes", mi) + ".primitives[" + std::to_string(pi) + "]";
      Primitive& prim = mesh.primitives.emplace_back();
      auto pos = gp.attributes.find("POSITION");
      if (pos == gp.attributes.end()) r.fail(where + ".attributes", "has no POSITION");
      prim.positions = r.read_points(pos->second, where + ".attributes.POSITION");
      const size_t nv = prim.vertex_count();
      if (auto nrm = gp.attributes.find("NORMAL"); nrm != gp.attributes.end()) {
        prim.normals = r.read_points(nrm->second, where + ".attributes.NORMAL");
        if (static_cast<size_t>(prim.normals.rows()) != nv)
          r.fail(where + ".attributes.NORMAL", "count differs from POSITION");
      }
      if (auto uv = gp.attributes.find("TEXCOORD_0"); uv != gp.attributes.end()) {
        prim.texcoords = r.read_floats(uv->second, where + ".attributes.TEXCOORD_0", 2);
        if (prim.texcoords.size() != 2 * nv) r.fail(where + ".attributes.TEXCOORD_0", "count differs from POSITION");
      }
      if (auto col = gp.attributes.find("COLOR_0"); col != gp.attributes.end()) {
        const std::string cw = where + ".attributes.COLOR_0";
        const int comps = r.accessor(col->second, cw).type == TINYGLTF_TYPE_VEC3 ? 3 : 4;
        const std::vector<float> c = r.read_floats(col->second, cw, comps);
        if (c.size() != comps * nv) r.fail(cw, "count differs from POSITION");
        prim.colors.assign(4 * nv, 1.0f);
        for (size_t v = 0; v < nv; ++v) std::copy_n(&c[comps * v], comps, &prim.colors[4 * v]);
      }
      prim.indices = triangle_indices(gp, r, nv, where);
      read_influences(gp, r, nv, where, prim, report);
      if (gp.targets.size() != ntargets)
        r.fail(where + ".targets", "has " + std::to_string(gp.targets.size()) + " morph targets, primitive 0 has " +
                                       std::to_string(ntargets));
      for (size_t ti = 0; ti < gp.targets.size(); ++ti) {
        const auto& tgt = gp.targets[ti];
        const std::string twhere = where + ".targets[" + std::to_string(ti) + "]";
        r.charge(nv * 3 * sizeof(double), twhere);
        Points dp = Points::Zero(nv, 3), dn;
        if (auto it = tgt.find("POSITION"); it != tgt.end()) {
          dp = r.read_points(it->second, twhere + ".POSITION");
          if (static_cast<size_t>(dp.rows()) != nv)
            r.fail(twhere + ".POSITION", "count differs from the primitive's POSITION");
        }
        if (auto it = tgt.find("NORMAL"); it != tgt.end() && prim.normals.rows()) {
          dn = r.read_points(it->second, twhere + ".NORMAL");
          if (static_cast<size_t>(dn.rows()) != nv)
            r.fail(twhere + ".NORMAL", "count differs from the primitive's POSITION");
        }
        prim.targets.push_back(make_sparse_target(dp, dn, ti < target_names.size() ? target_names[ti] : ""));
      }
    }
    for (double v : gm.weights)
      if (!fits_float(v)) r.fail(idx("meshes", mi) + ".weights", "is not a finite single-precision number");
    mesh.default_weights.assign(gm.weights.begin(), gm.weights.end());
    if (!mesh.default_weights.empty() && mesh.default_weights.size() != ntargets)
      r.fail(idx("meshes", mi) + ".weights", "has " + std::to_string(mesh.default_weights.size()) + " weights for " +
                                                 std::to_string(ntargets) + " morph targets");
    mesh.default_weights.resize(ntargets, 0.0f);
  }
}

void read_skins(const Model& m, const Reader& r, Scene& s) {
  s.skins.resize(m.skins.size());
  for (size_t si = 0; si < m.skins.size(); ++si) {
    const tinygltf::Skin& gs = m.skins[si];
    Skin& skin = s.skins[si];
    const std::string where = idx("skins", si);
    skin.name = gs.name;
    skin.skeleton = gs.skeleton;
    if (gs.joints.empty()) r.fail(where + ".joints", "is empty");
    for (size_t k = 0; k < gs.joints.size(); ++k) {
      const int j = gs.joints[k];
      if (j < 0 || static_cast<size_t>(j) >= s.nodes.size())
        r.fail(where + ".joints[" + std::to_string(k) + "]", "node index " + std::to_string(j) + " out of range");
      skin.joints.push_back(j);
    }
    skin.inverse_bind.assign(gs.joints.size(), Mat4::Identity());
    if (gs.inverseBindMatrices >= 0) {
      const std::vector<float> f = r.read_floats(gs.inverseBindMatrices, where + ".inverseBindMatrices", 16);
      if (f.size() / 16 < gs.joints.size())
        r.fail(where + ".inverseBindMatrices", "has " + std::to_string(f.size() / 16) + " matrices for " +
                                                   std::to_string(gs.joints.size()) + " joints");
      for (size_t k = 0; k < gs.joints.size(); ++k) std::copy_n(f.data() + 16 * k, 16, skin.inverse_bind[k].data());
    }
  }
  // Joint indices of every skinned primitive must address the skin its node uses.
  for (size_t ni = 0; ni < s.nodes.size(); ++ni) {
    const Node& n = s.nodes[ni];
    if (n.mesh < 0 || n.skin < 0) continue;
    const size_t nj = s.skins[n.skin].joints.size();
    const Mesh& mesh = s.meshes[n.mesh];
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const Influences& inf = mesh.primitives[pi].influences;
      for (size_t k = 0; k < inf.joints.size(); ++k)
        if (inf.joints[k] >= nj)
          r.fail(idx("meshes", n.mesh) + ".primitives[" + std::to_string(pi) + "].attributes.JOINTS_" +
                     std::to_string((k % inf.per_vertex) / 4),
                 "vertex " + std::to_string(k / inf.per_vertex) + " uses joint " + std::to_string(inf.joints[k]) +
                     " but skin " + std::to_string(n.skin) + " (used by node " + std::to_string(ni) + ") has " +
                     std::to_string(nj) + " joints");
    }
  }
}

// Rotation keys must be unit quaternions, but files round them (0.707 literals, normalised
// integers): normalise them once here so every sampler interpolates unit quaternions.
// CUBICSPLINE tangents are derivatives, not rotations, and stay as they are.
void normalize_rotation_keys(Track& tr) {
  const bool cubic = tr.interpolation == Interpolation::CubicSpline;
  const size_t stride = cubic ? 12 : 4, offset = cubic ? 4 : 0;
  for (size_t k = 0; k < tr.times.size(); ++k) {
    float* q = tr.values.data() + k * stride + offset;
    const float n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0)
      for (int c = 0; c < 4; ++c) q[c] /= n;
    else
      q[0] = q[1] = q[2] = 0, q[3] = 1;
  }
}

void read_animations(const Model& m, const Reader& r, Scene& s) {
  size_t ignored = 0;
  for (size_t ai = 0; ai < m.animations.size(); ++ai) {
    const tinygltf::Animation& ga = m.animations[ai];
    Clip& clip = s.clips.emplace_back();
    clip.name = ga.name.empty() ? "animation_" + std::to_string(ai) : ga.name;
    for (size_t ci = 0; ci < ga.channels.size(); ++ci) {
      const tinygltf::AnimationChannel& ch = ga.channels[ci];
      const std::string cwhere = idx("animations", ai) + ".channels[" + std::to_string(ci) + "]";
      if (ch.target_node < 0) {  // spec: a channel without target.node is ignored (extensions may use it)
        ++ignored;
        continue;
      }
      if (static_cast<size_t>(ch.target_node) >= s.nodes.size())
        r.fail(cwhere + ".target.node", "node index " + std::to_string(ch.target_node) + " out of range");
      if (ch.sampler < 0 || static_cast<size_t>(ch.sampler) >= ga.samplers.size())
        r.fail(cwhere + ".sampler", "sampler index " + std::to_string(ch.sampler) + " out of range");
      const tinygltf::AnimationSampler& gsmp = ga.samplers[ch.sampler];
      const std::string swhere = idx("animations", ai) + ".samplers[" + std::to_string(ch.sampler) + "]";
      Track tr;
      tr.target = s.joint_of_node[ch.target_node];
      const Node& node = s.nodes[ch.target_node];
      if (ch.target_path == "translation") {
        tr.path = TrackPath::Translation;
        tr.width = 3;
      } else if (ch.target_path == "rotation") {
        tr.path = TrackPath::Rotation;
        tr.width = 4;
      } else if (ch.target_path == "scale") {
        tr.path = TrackPath::Scale;
        tr.width = 3;
      } else if (ch.target_path == "weights") {
        tr.path = TrackPath::Weights;
        if (node.mesh < 0)
          r.fail(cwhere + ".target",
                 "animates weights of node " + std::to_string(ch.target_node) + ", which has no mesh");
        tr.width = static_cast<int>(s.meshes[node.mesh].target_count());
        if (tr.width == 0)
          r.fail(cwhere + ".target",
                 "animates weights of mesh " + std::to_string(node.mesh) + ", which has no morph targets");
      } else {
        r.fail(cwhere + ".target.path", "unknown path \"" + ch.target_path + "\"");
      }
      if (node.matrix && tr.path != TrackPath::Weights)
        r.fail(cwhere + ".target",
               "animates node " + std::to_string(ch.target_node) + ", which is given by a matrix (glTF forbids this)");
      if (gsmp.interpolation.empty() || gsmp.interpolation == "LINEAR")
        tr.interpolation = Interpolation::Linear;
      else if (gsmp.interpolation == "STEP")
        tr.interpolation = Interpolation::Step;
      else if (gsmp.interpolation == "CUBICSPLINE")
        tr.interpolation = Interpolation::CubicSpline;
      else
        r.fail(swhere + ".interpolation", "unknown interpolation \"" + gsmp.interpolation + "\"");
      tr.times = r.read_floats(gsmp.input, swhere + ".input", 1, false);
      const int out_components = tr.path == TrackPath::Weights ? 1 : tr.width;
      tr.values = r.read_floats(gsmp.output, swhere + ".output", out_components, false);
      // Name the accessors in the messages: that is where the data is wrong.
      try {
        tr.validate(r.file(), swhere);
      } catch (const InputError& e) {
        const bool about_times =
            e.problem().find("key") != std::string::npos && e.problem().find("output") == std::string::npos;
        r.fail(swhere + (about_times ? ".input (accessors[" + std::to_string(gsmp.input) + "])"
                                     : ".output (accessors[" + std::to_string(gsmp.output) + "])"),
               e.problem());
      }
      if (tr.path == TrackPath::Rotation) normalize_rotation_keys(tr);
      clip.tracks.push_back(std::move(tr));
    }
  }
  if (ignored) warn(r.file() + ": ignored " + std::to_string(ignored) + " animation channel(s) without target.node");
}

// animkit's cage rigs: node extras {"animkit_cage": {"cage": NODE, "method": "mvc"|"green"}}.
// Only the structure is read here; bind_cages() (load_scene) checks the cage and computes
// the coordinates.
void read_cage_bindings(const Model& m, const Reader& r, Scene& s) {
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const tinygltf::Value& ex = m.nodes[i].extras;
    if (!ex.IsObject() || !ex.Has("animkit_cage")) continue;
    const std::string where = idx("nodes", i) + ".extras.animkit_cage";
    const tinygltf::Value& c = ex.Get("animkit_cage");
    if (!c.IsObject()) r.fail(where, "must be an object {\"cage\": node index, \"method\": \"mvc\"|\"green\"}");
    if (!c.Has("cage") || !c.Get("cage").IsInt()) r.fail(where + ".cage", "must be a node index");
    CageBinding b;
    b.node = static_cast<int>(i);
    b.cage_node = c.Get("cage").GetNumberAsInt();
    if (b.cage_node < 0 || static_cast<size_t>(b.cage_node) >= m.nodes.size())
      r.fail(where + ".cage", "node index " + std::to_string(b.cage_node) + " out of range (the file has " +
                                  std::to_string(m.nodes.size()) + " nodes)");
    b.method = CageMethod::MeanValue;
    if (c.Has("method")) {
      const tinygltf::Value& mv = c.Get("method");
      const std::string method = mv.IsString() ? mv.Get<std::string>() : "";
      if (method == "green")
        b.method = CageMethod::Green;
      else if (method != "mvc")
        r.fail(where + ".method", "must be \"mvc\" or \"green\"");
    }
    s.cages.push_back(b);
  }
}

Scene convert(const Model& m, const std::string& file, const std::string& format, size_t bytes_read) {
  Reader r(m, file, bytes_read);
  Scene s;
  s.source = file;
  s.format = format;
  read_nodes(m, r, s);
  s.build_skeleton();
  WeightReport report;
  read_meshes(m, r, s, report);
  read_skins(m, r, s);
  read_animations(m, r, s);
  read_cage_bindings(m, r, s);
  detail::read_materials(m, file, s);
  detail::read_bvh_channels(m, file, s);
  detail::read_clip_rates(m, s);
  if (report.renormalised)
    warn(file + ": " + std::to_string(report.renormalised) +
         " vertex weight set(s) did not sum to 1 and were normalised (first: " + report.first_where + ")");
  return s;
}

bool no_image_loader(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                     void*) {
  return true;  // images are not decoded: animkit never needs their pixels
}

// tinygltf's messages: the first 300 bytes (one quotes a whole data URI), without the JSON
// library's "[json.exception...]" tags.
std::string first_line_of(const std::string& s) { return user_message(s, 300); }

}  // namespace

Scene load_gltf_from_memory(const unsigned char* bytes, size_t size, const std::string& name,
                            const std::string& base_dir, const GltfReadOptions& options) {
  if (size > 0xFFFFFFFFu) throw InputError(name, "", "file larger than 4 GiB");
  if (size == 0) throw InputError(name, "byte 0", "empty file");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&no_image_loader, nullptr);
  Model model;
  std::string err, warn_msg;
  const bool glb = size >= 4 && std::memcmp(bytes, "glTF", 4) == 0;
  detail::ExternalFiles files;
  const unsigned char* json = bytes;
  size_t json_size = size;
  if (glb) {
    if (size < 20)
      throw InputError(name, "byte 0",
                       "truncated GLB: " + std::to_string(size) + " bytes, the header and first chunk header need 20");
    uint32_t declared;
    std::memcpy(&declared, bytes + 8, 4);
    if (declared > size)
      throw InputError(name, "byte 8",
                       "truncated GLB: header declares " + std::to_string(declared) + " bytes, the file has " +
                           std::to_string(size));
    detail::check_glb_chunks(bytes, declared, name);
    std::memcpy(&json_size, bytes + 12, 4);
    json_size = static_cast<uint32_t>(json_size);
    json = bytes + 20;
  }
  files = detail::resolve_external_files(json, json_size, glb ? 20 : 0, name, base_dir, options);
  loader.SetFsCallbacks(detail::admitted_file_callbacks(&files));
  bool ok;
  try {
    ok = glb ? loader.LoadBinaryFromMemory(&model, &err, &warn_msg, bytes, static_cast<unsigned>(size), base_dir)
             : loader.LoadASCIIFromString(&model, &err, &warn_msg, reinterpret_cast<const char*>(bytes),
                                          static_cast<unsigned>(size), base_dir);
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(name, glb ? "GLB container" : "JSON", "too large to load (out of memory)");
  } catch (const std::exception&) {
    // tinygltf indexes some arrays with at() (e.g. an image's bufferView into an empty buffer).
    throw InputError(name, glb ? "GLB container" : "JSON", "inconsistent file (an index or size out of range)");
  }
  if (!ok)
    throw InputError(name, glb ? "GLB container" : "JSON",
                     first_line_of(err.empty() ? "tinygltf could not parse the file" : err));
  // tinygltf reports some problems (e.g. a channel target without "node", as in pre-release
  // glTF 2.0 drafts) in `err` yet succeeds, dropping the element: pass them on as warnings.
  if (!err.empty()) warn(name + ": " + first_line_of(err) + " (element ignored)");
  if (model.asset.version.rfind("2.", 0) != 0)
    throw InputError(name, "asset.version", "\"" + model.asset.version + "\" is not glTF 2.x");
  Scene scene = convert(model, name, glb ? "glTF 2.0 binary (.glb)" : "glTF 2.0 (.gltf)", size + files.bytes);
  scene.springs = detail::read_spring_bones(files.json, name, scene);
  scene.constraints = detail::read_node_constraints(files.json, name, scene);
  scene.humanoid = detail::read_vrm_humanoid(files.json, name, scene);
  std::vector<std::vector<unsigned char>> buffers;
  for (tinygltf::Buffer& b : model.buffers) buffers.push_back(std::move(b.data));
  scene.gltf_source =
      detail::make_gltf_source(scene, std::move(files.json), std::move(buffers), std::move(files.image_files));
  detail::attach_image_sources(scene);
  return scene;
}

Scene load_gltf(const std::string& path, const GltfReadOptions& options) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  std::string base = std::filesystem::path(path).parent_path().string();
  return load_gltf_from_memory(bytes.data(), bytes.size(), path, base, options);
}

}  // namespace animkit
