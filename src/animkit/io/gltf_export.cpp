#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/version.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/io/gltf.h"

namespace animkit {
namespace {

// Appends typed arrays to one buffer, one bufferView + accessor per array, 4-byte aligned.
class Packer {
 public:
  Packer(tinygltf::Model& m, const std::string& path) : m_(m), path_(path) { m_.buffers.emplace_back(); }

  int add(const void* data, size_t bytes, size_t count, int component_type, int type, int target,
          bool normalized = false) {
    auto& buf = m_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = buf.size();
    bv.byteLength = bytes;
    bv.target = target;
    buf.insert(buf.end(), static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + bytes);
    m_.bufferViews.push_back(bv);
    tinygltf::Accessor a;
    a.bufferView = static_cast<int>(m_.bufferViews.size()) - 1;
    a.byteOffset = 0;
    a.componentType = component_type;
    a.count = count;
    a.type = type;
    a.normalized = normalized;
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size()) - 1;
  }

  // Float data with min/max (required for POSITION and animation inputs, harmless elsewhere).
  int add_floats(const float* data, size_t count, int components, int type, int target, bool bounds) {
    for (size_t i = 0; i < count * components; ++i)
      if (!std::isfinite(data[i]))
        throw InputError(path_, "accessors[" + std::to_string(m_.accessors.size()) + "]",
                         "element " + std::to_string(i / components) +
                             " is not finite (the input's numbers overflow); nothing was written");
    const int ai = add(data, count * components * sizeof(float), count, TINYGLTF_COMPONENT_TYPE_FLOAT, type, target);
    if (bounds && count) {
      auto& a = m_.accessors[ai];
      a.minValues.assign(components, std::numeric_limits<double>::infinity());
      a.maxValues.assign(components, -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < components; ++c) {
          a.minValues[c] = std::min<double>(a.minValues[c], data[i * components + c]);
          a.maxValues[c] = std::max<double>(a.maxValues[c], data[i * components + c]);
        }
    }
    return ai;
  }

 private:
  tinygltf::Model& m_;
  std::string path_;
};

constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

std::vector<double> to_doubles(const float* p, int n) { return std::vector<double>(p, p + n); }

}  // namespace

void save_gltf(const Scene& scene, const std::string& path) {
  const std::string ext = file_extension(path);
  if (ext != ".glb" && ext != ".gltf") throw InputError(path, "", "glTF output must end in .glb or .gltf");
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = std::string("animkit ") + version_string;
  Packer pack(m, path);

  for (const Node& n : scene.nodes) {
    tinygltf::Node gn;
    gn.name = n.name;
    if (n.matrix) {
      gn.matrix = to_doubles(n.matrix->data(), 16);
    } else {
      const Transform& t = n.local;
      if (!t.translation.isZero(0)) gn.translation = {t.translation.x(), t.translation.y(), t.translation.z()};
      if (!t.rotation.coeffs().isApprox(Quat::Identity().coeffs(), 0))
        gn.rotation = {t.rotation.x(), t.rotation.y(), t.rotation.z(), t.rotation.w()};
      if (!t.scale.isOnes(0)) gn.scale = {t.scale.x(), t.scale.y(), t.scale.z()};
    }
    gn.mesh = n.mesh;
    gn.skin = n.skin;
    gn.weights.assign(n.weights.begin(), n.weights.end());
    for (const std::vector<double>* v : {&gn.matrix, &gn.translation, &gn.rotation, &gn.scale, &gn.weights})
      for (double x : *v)
        if (!std::isfinite(x))
          throw InputError(path, "nodes[" + std::to_string(m.nodes.size()) + "]",
                           "a transform is not finite (the input's numbers overflow); nothing was written");
    m.nodes.push_back(gn);
  }
  for (const CageBinding& b : scene.cages) {
    tinygltf::Value::Object cage;
    cage["cage"] = tinygltf::Value(b.cage_node);
    cage["method"] = tinygltf::Value(std::string(to_string(b.method)));
    tinygltf::Value::Object extras;
    extras["animkit_cage"] = tinygltf::Value(cage);
    m.nodes.at(b.node).extras = tinygltf::Value(extras);
  }
  tinygltf::Scene gs;
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const int p = scene.nodes[i].parent;
    if (p < 0)
      gs.nodes.push_back(static_cast<int>(i));
    else
      m.nodes[p].children.push_back(static_cast<int>(i));
  }
  m.scenes.push_back(gs);
  m.defaultScene = 0;

  for (const Mesh& mesh : scene.meshes) {
    tinygltf::Mesh gm;
    gm.name = mesh.name;
    for (const Primitive& p : mesh.primitives) {
      tinygltf::Primitive gp;
      gp.mode = TINYGLTF_MODE_TRIANGLES;
      const size_t nv = p.vertex_count();
      gp.attributes["POSITION"] = pack.add_floats(p.positions.data(), nv, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, true);
      if (p.normals.rows())
        gp.attributes["NORMAL"] = pack.add_floats(p.normals.data(), nv, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
      const int K = p.influences.per_vertex;
      for (int s = 0; K && s < K / 4; ++s) {
        std::vector<uint16_t> j(nv * 4);
        std::vector<float> w(nv * 4);
        for (size_t v = 0; v < nv; ++v)
          for (int c = 0; c < 4; ++c) {
            w[v * 4 + c] = p.influences.weights[v * K + s * 4 + c];
            // Unused slots point at joint 0 with weight 0, as the validator expects.
            j[v * 4 + c] = w[v * 4 + c] > 0 ? p.influences.joints[v * K + s * 4 + c] : 0;
          }
        gp.attributes["JOINTS_" + std::to_string(s)] = pack.add(
            j.data(), j.size() * 2, nv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, kArrayBuffer);
        gp.attributes["WEIGHTS_" + std::to_string(s)] =
            pack.add_floats(w.data(), nv, 4, TINYGLTF_TYPE_VEC4, kArrayBuffer, false);
      }
      if (!p.indices.empty())
        gp.indices = pack.add(p.indices.data(), p.indices.size() * 4, p.indices.size(),
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, kElementArrayBuffer);
      for (const MorphTarget& t : p.targets) {
        // Dense deltas: glTF morph targets address every vertex (sparse accessors would too, but
        // not every consumer reads them).
        Points dp = Points::Zero(nv, 3), dn;
        if (t.normal_deltas.rows()) dn = Points::Zero(nv, 3);
        for (size_t k = 0; k < t.indices.size(); ++k) {
          dp.row(t.indices[k]) = t.position_deltas.row(k);
          if (dn.rows()) dn.row(t.indices[k]) = t.normal_deltas.row(k);
        }
        std::map<std::string, int> tgt;
        tgt["POSITION"] = pack.add_floats(dp.data(), nv, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, true);
        if (dn.rows() && p.normals.rows())
          tgt["NORMAL"] = pack.add_floats(dn.data(), nv, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
        gp.targets.push_back(tgt);
      }
      gm.primitives.push_back(gp);
    }
    if (mesh.target_count()) {
      gm.weights.assign(mesh.default_weights.begin(), mesh.default_weights.end());
      tinygltf::Value::Array names;
      for (const MorphTarget& t : mesh.primitives[0].targets) names.emplace_back(t.name);
      tinygltf::Value::Object extras;
      extras["targetNames"] = tinygltf::Value(names);
      gm.extras = tinygltf::Value(extras);
    }
    m.meshes.push_back(gm);
  }

  for (const Skin& skin : scene.skins) {
    tinygltf::Skin gs2;
    gs2.name = skin.name;
    gs2.joints = skin.joints;
    gs2.skeleton = skin.skeleton;
    std::vector<float> ibm(16 * skin.inverse_bind.size());
    for (size_t k = 0; k < skin.inverse_bind.size(); ++k) {
      Mat4 a = skin.inverse_bind[k];
      a.row(3) << 0, 0, 0, 1;  // exactly affine, as the validator requires
      std::memcpy(&ibm[16 * k], a.data(), 16 * sizeof(float));
    }
    gs2.inverseBindMatrices = pack.add_floats(ibm.data(), skin.inverse_bind.size(), 16, TINYGLTF_TYPE_MAT4, 0, false);
    m.skins.push_back(gs2);
  }

  for (const Clip& clip : scene.clips) {
    tinygltf::Animation ga;
    ga.name = clip.name;
    for (const Track& tr : clip.tracks) {
      tinygltf::AnimationSampler smp;
      smp.input = pack.add_floats(tr.times.data(), tr.times.size(), 1, TINYGLTF_TYPE_SCALAR, 0, true);
      const int type = tr.path == TrackPath::Weights ? TINYGLTF_TYPE_SCALAR
                       : tr.width == 4               ? TINYGLTF_TYPE_VEC4
                                                     : TINYGLTF_TYPE_VEC3;
      const int comps = tr.path == TrackPath::Weights ? 1 : tr.width;
      smp.output = pack.add_floats(tr.values.data(), tr.values.size() / comps, comps, type, 0, false);
      smp.interpolation = to_string(tr.interpolation);
      ga.samplers.push_back(smp);
      tinygltf::AnimationChannel ch;
      ch.sampler = static_cast<int>(ga.samplers.size()) - 1;
      ch.target_node = scene.node_of_joint.at(tr.target);
      ch.target_path = to_string(tr.path);
      ga.channels.push_back(ch);
    }
    m.animations.push_back(ga);
  }
  m.buffers[0].uri.clear();
  // A scene of nodes only (a skeleton without motion, e.g. from an .osim model) has no binary
  // data: an empty buffer would make a GLB with an empty BIN chunk, which readers reject.
  if (m.buffers[0].data.empty()) m.buffers.clear();

  write_file_atomic(path, [&](std::ostream& out) {
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&m, out, /*prettyPrint=*/ext == ".gltf", /*writeBinary=*/ext == ".glb"))
      throw InputError(path, "", "tinygltf could not serialise the scene");
  });
}

}  // namespace animkit
