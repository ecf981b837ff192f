// The binary side of writing glTF (gltf_layout.h).
#include "animkit/io/gltf_layout.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/gltf_source.h"

namespace animkit::detail {

using json = nlohmann::json;

namespace {

constexpr int kFloat = 5126;

std::string at(const char* what, size_t i) { return std::string(what) + "[" + std::to_string(i) + "]"; }

int components_of(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4" || type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

// A JSON index: a non-negative integer (parsed as unsigned, or made here as int).
bool is_index(const json& v) { return v.is_number_integer() && v.get<int64_t>() >= 0; }

uint64_t uint_or(const json& o, const char* key, uint64_t fallback) {
  if (!o.is_object()) return fallback;
  auto it = o.find(key);
  return it != o.end() && is_index(*it) ? it->get<uint64_t>() : fallback;
}

// Calls f on every member of `obj[key]` when that is an object (an attribute map).
template <class J, class F>
void each_member(J& obj, const char* key, F&& f) {
  if (!obj.is_object()) return;
  auto it = obj.find(key);
  if (it == obj.end() || !it->is_object()) return;
  for (auto& kv : it->items()) f(kv.value());
}
template <class J, class F>
void each_element(J& obj, const char* key, F&& f) {
  if (!obj.is_object()) return;
  auto it = obj.find(key);
  if (it == obj.end() || !it->is_array()) return;
  for (auto& e : *it)
    if (e.is_object()) f(e);
}
template <class J, class F>
void member(J& obj, const char* key, F&& f) {
  if (!obj.is_object()) return;
  auto it = obj.find(key);
  if (it != obj.end()) f(*it);
}
template <class J, class F>
void extension(J& obj, const char* name, F&& f) {
  member(obj, "extensions", [&](J& ext) { member(ext, name, [&](J& e) { f(e); }); });
}

// Every place glTF 2.0 (and the extensions scanned below) puts an accessor index.
template <class J, class F>
void accessor_refs(J& doc, F&& f) {
  each_element(doc, "meshes", [&](J& mesh) {
    each_element(mesh, "primitives", [&](J& prim) {
      each_member(prim, "attributes", f);
      member(prim, "indices", f);
      each_element(prim, "targets", [&](J& target) {
        for (auto& kv : target.items()) f(kv.value());
      });
    });
  });
  each_element(doc, "skins", [&](J& skin) { member(skin, "inverseBindMatrices", f); });
  each_element(doc, "animations", [&](J& anim) {
    each_element(anim, "samplers", [&](J& s) {
      member(s, "input", f);
      member(s, "output", f);
    });
  });
  each_element(doc, "nodes", [&](J& node) {
    extension(node, "EXT_mesh_gpu_instancing", [&](J& e) { each_member(e, "attributes", f); });
  });
}

// Every place a bufferView index appears.
template <class J, class F>
void view_refs(J& doc, F&& f) {
  each_element(doc, "accessors", [&](J& a) {
    member(a, "bufferView", f);
    member(a, "sparse", [&](J& sp) {
      member(sp, "indices", [&](J& i) { member(i, "bufferView", f); });
      member(sp, "values", [&](J& v) { member(v, "bufferView", f); });
    });
  });
  each_element(doc, "images", [&](J& im) { member(im, "bufferView", f); });
  each_element(doc, "meshes", [&](J& mesh) {
    each_element(mesh, "primitives", [&](J& prim) {
      extension(prim, "KHR_draco_mesh_compression", [&](J& e) { member(e, "bufferView", f); });
    });
  });
}

// Extensions whose indices into accessors and bufferViews are all among those scanned above
// (most hold none): with any other in use, nothing is removed or renumbered.
bool references_known(const json& doc) {
  auto it = doc.find("extensionsUsed");
  if (it == doc.end() || !it->is_array()) return true;
  for (const json& e : *it) {
    if (!e.is_string()) return false;
    const std::string n = e.get<std::string>();
    if (n.rfind("KHR_materials_", 0) == 0) continue;
    static const std::set<std::string> known = {
        "KHR_texture_transform", "KHR_lights_punctual",     "KHR_mesh_quantization",      "KHR_texture_basisu",
        "EXT_texture_webp",      "EXT_texture_avif",        "KHR_xmp_json_ld",            "KHR_animation_pointer",
        "EXT_mesh_gpu_instancing", "KHR_draco_mesh_compression", "EXT_lights_image_based",
        "VRMC_springBone",       "VRMC_node_constraint"};  // node indices only
    if (!known.count(n)) return false;
  }
  return true;
}

size_t array_size(const json& doc, const char* key) {
  auto it = doc.find(key);
  return it != doc.end() && it->is_array() ? it->size() : 0;
}

// The referenced indices, or false if one is not a valid index (then nothing is renumbered).
template <class Refs>
bool collect(const json& doc, size_t count, Refs refs, std::set<uint64_t>* out) {
  bool valid = true;
  refs(doc, [&](const json& r) {
    if (!is_index(r) || r.get<uint64_t>() >= count)
      valid = false;
    else
      out->insert(r.get<uint64_t>());
  });
  return valid;
}

}  // namespace

std::string base64(const unsigned char* data, size_t size) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (size_t i = 0; i < size; i += 3) {
    const uint32_t n = (uint32_t(data[i]) << 16) | (i + 1 < size ? uint32_t(data[i + 1]) << 8 : 0) |
                       (i + 2 < size ? uint32_t(data[i + 2]) : 0);
    out += digits[(n >> 18) & 63];
    out += digits[(n >> 12) & 63];
    out += i + 1 < size ? digits[(n >> 6) & 63] : '=';
    out += i + 2 < size ? digits[n & 63] : '=';
  }
  return out;
}

std::vector<unsigned char> base64_decode(const std::string& text, const std::string& file, const std::string& where) {
  std::vector<unsigned char> out;
  out.reserve(text.size() / 4 * 3);
  uint32_t acc = 0;
  int bits = 0;
  for (char ch : text) {
    int v;
    if (ch >= 'A' && ch <= 'Z') v = ch - 'A';
    else if (ch >= 'a' && ch <= 'z') v = ch - 'a' + 26;
    else if (ch >= '0' && ch <= '9') v = ch - '0' + 52;
    else if (ch == '+' || ch == '-') v = 62;
    else if (ch == '/' || ch == '_') v = 63;
    else if (ch == '=' || ch == '\n' || ch == '\r') continue;
    else throw InputError(file, where, "not base64 (a character outside its alphabet)");
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

GltfLayout::GltfLayout(json& doc, const GltfSource* source, std::string source_name, std::string path)
    : doc_(doc), source_(source), source_name_(std::move(source_name)), path_(std::move(path)) {
  auto it = doc_.find("bufferViews");
  if (!source_ || it == doc_.end() || !it->is_array()) return;
  for (size_t i = 0; i < it->size(); ++i) {
    const json& v = (*it)[i];
    const uint64_t b = uint_or(v, "buffer", UINT64_MAX), off = uint_or(v, "byteOffset", 0),
                   len = uint_or(v, "byteLength", UINT64_MAX);
    if (b >= source_->buffers.size())
      throw InputError(source_name_, at("bufferViews", i) + ".buffer", "not a buffer of the file");
    const auto& buf = source_->buffers[b];
    if (len > buf.size() || off > buf.size() - len)
      throw InputError(source_name_, at("bufferViews", i),
                       "bytes " + std::to_string(off) + " + " + std::to_string(len) + " lie outside buffers[" +
                           std::to_string(b) + "] (" + std::to_string(buf.size()) + " bytes)");
    views_.push_back(View{buf.data() + off, static_cast<size_t>(len), {}});
  }
}

int GltfLayout::add_view(std::vector<unsigned char> bytes, int target) {
  json v = {{"buffer", 0}, {"byteLength", bytes.size()}};
  if (target) v["target"] = target;
  if (!doc_.contains("bufferViews") || !doc_["bufferViews"].is_array()) doc_["bufferViews"] = json::array();
  doc_["bufferViews"].push_back(std::move(v));
  View view;
  view.owned = std::move(bytes);
  view.data = view.owned.data();
  view.size = view.owned.size();
  views_.push_back(std::move(view));
  return static_cast<int>(views_.size()) - 1;
}

int GltfLayout::add_accessor(const void* data, size_t bytes, size_t count, int component_type, const char* type,
                             int target) {
  const auto* p = static_cast<const unsigned char*>(data);
  const int view = add_view(std::vector<unsigned char>(p, p + bytes), target);
  if (!doc_.contains("accessors") || !doc_["accessors"].is_array()) doc_["accessors"] = json::array();
  doc_["accessors"].push_back(
      {{"bufferView", view}, {"componentType", component_type}, {"count", count}, {"type", type}});
  return static_cast<int>(doc_["accessors"].size()) - 1;
}

int GltfLayout::add_floats(const float* data, size_t count, int components, const char* type, int target,
                           bool bounds) {
  const size_t next = array_size(doc_, "accessors");
  for (size_t i = 0; i < count * components; ++i)
    if (!std::isfinite(data[i]))
      throw InputError(path_, at("accessors", next),
                       "element " + std::to_string(i / components) +
                           " is not finite (the input's numbers overflow); nothing was written");
  const int ai = add_accessor(data, count * components * sizeof(float), count, kFloat, type, target);
  if (bounds && count) {
    std::vector<double> lo(components, std::numeric_limits<double>::infinity()), hi(components, -lo[0]);
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < components; ++c) {
        lo[c] = std::min<double>(lo[c], data[i * components + c]);
        hi[c] = std::max<double>(hi[c], data[i * components + c]);
      }
    doc_["accessors"][ai]["min"] = lo;
    doc_["accessors"][ai]["max"] = hi;
  }
  return ai;
}

void GltfLayout::check_source_floats() const {
  auto acc = doc_.find("accessors");
  auto bv = doc_.find("bufferViews");
  if (acc == doc_.end() || !acc->is_array() || bv == doc_.end() || !bv->is_array()) return;
  auto check = [&](size_t ai, uint64_t view, uint64_t offset, uint64_t count, int comps, uint64_t stride,
                   const std::string& where) {
    if (view >= views_.size() || !views_[view].owned.empty()) return;  // made here: checked when made
    const View& v = views_[view];
    const uint64_t elem = 4ull * comps;
    if (stride == 0) stride = elem;
    if (count == 0) return;
    if (offset > v.size || elem > v.size - offset || (count - 1) > (v.size - offset - elem) / stride)
      throw InputError(source_name_, where, "reads past the end of bufferViews[" + std::to_string(view) + "]");
    for (uint64_t e = 0; e < count; ++e)
      for (int c = 0; c < comps; ++c) {
        float f;
        std::memcpy(&f, v.data + offset + e * stride + 4 * c, 4);
        if (!std::isfinite(f))
          throw InputError(source_name_, where,
                           "element " + std::to_string(e) + " is not finite; nothing was written");
      }
    (void)ai;
  };
  for (size_t i = 0; i < acc->size(); ++i) {
    const json& a = (*acc)[i];
    if (!a.is_object() || uint_or(a, "componentType", 0) != kFloat) continue;
    const int comps = components_of(a.value("type", std::string()));
    if (!comps) continue;
    const uint64_t count = uint_or(a, "count", 0);
    if (a.contains("bufferView")) {
      const uint64_t view = uint_or(a, "bufferView", UINT64_MAX);
      const uint64_t stride = view < bv->size() ? uint_or((*bv)[view], "byteStride", 0) : 0;
      check(i, view, uint_or(a, "byteOffset", 0), count, comps, stride, at("accessors", i));
    }
    if (auto sp = a.find("sparse"); sp != a.end() && sp->is_object() && sp->contains("values")) {
      const json& values = (*sp)["values"];
      check(i, uint_or(values, "bufferView", UINT64_MAX), uint_or(values, "byteOffset", 0), uint_or(*sp, "count", 0),
            comps, 0, at("accessors", i) + ".sparse.values");
    }
  }
}

void GltfLayout::drop_unreferenced() {
  if (!source_ || !references_known(doc_)) return;
  const json& before = source_->json;
  auto acc_refs = [](auto& d, auto&& f) { accessor_refs(d, f); };
  auto bv_refs = [](auto& d, auto&& f) { view_refs(d, f); };

  // Accessors the source's known places used and the output's no longer use.
  const size_t src_acc = array_size(before, "accessors"), out_acc = array_size(doc_, "accessors");
  std::set<uint64_t> used_before, used_now;
  if (!collect(before, src_acc, acc_refs, &used_before) || !collect(doc_, out_acc, acc_refs, &used_now)) return;
  std::vector<int64_t> acc_map(out_acc);
  json accessors = json::array();
  for (size_t i = 0; i < out_acc; ++i) {
    const bool dropped = i < src_acc && used_before.count(i) && !used_now.count(i);
    acc_map[i] = dropped ? -1 : static_cast<int64_t>(accessors.size());
    if (!dropped) accessors.push_back(std::move(doc_["accessors"][i]));
  }
  if (out_acc) {
    doc_["accessors"] = std::move(accessors);
    accessor_refs(doc_, [&](json& r) { r = acc_map[r.get<uint64_t>()]; });
  }

  // Then the bufferViews only those accessors (or a replaced image) used.
  const size_t src_views = array_size(before, "bufferViews"), out_views = views_.size();
  std::set<uint64_t> views_before, views_now;
  if (!collect(before, src_views, bv_refs, &views_before) || !collect(doc_, out_views, bv_refs, &views_now)) return;
  std::vector<int64_t> view_map(out_views);
  json list = json::array();
  std::vector<View> kept;
  for (size_t i = 0; i < out_views; ++i) {
    const bool dropped = i < src_views && views_before.count(i) && !views_now.count(i);
    view_map[i] = dropped ? -1 : static_cast<int64_t>(kept.size());
    if (dropped) continue;
    list.push_back(std::move(doc_["bufferViews"][i]));
    kept.push_back(std::move(views_[i]));
  }
  if (out_views) {
    doc_["bufferViews"] = std::move(list);
    views_ = std::move(kept);
    view_refs(doc_, [&](json& r) { r = view_map[r.get<uint64_t>()]; });
  }
}

void GltfLayout::write() {
  const bool glb = file_extension(path_) == ".glb" || file_extension(path_) == ".vrm";
  std::vector<unsigned char> bin;
  for (size_t k = 0; k < views_.size(); ++k) {
    while (bin.size() % 4) bin.push_back(0);  // every component type is aligned within 4 bytes
    json& v = doc_["bufferViews"][k];
    v["buffer"] = 0;
    if (bin.empty())
      v.erase("byteOffset");
    else
      v["byteOffset"] = bin.size();
    v["byteLength"] = views_[k].size;
    bin.insert(bin.end(), views_[k].data, views_[k].data + views_[k].size);
  }
  for (const char* key : {"bufferViews", "accessors"})
    if (doc_.contains(key) && doc_[key].is_array() && doc_[key].empty()) doc_.erase(key);
  if (views_.empty()) {
    doc_.erase("buffers");  // a scene of nodes only has no binary data (and a GLB no BIN chunk)
  } else {
    json buffer = {{"byteLength", bin.size()}};
    if (!glb) buffer["uri"] = "data:application/octet-stream;base64," + base64(bin.data(), bin.size());
    doc_["buffers"] = json::array({std::move(buffer)});
  }
  std::string text = doc_.dump(glb ? -1 : 2, ' ', false, json::error_handler_t::replace);
  if (!glb) {
    write_file_atomic(path_, [&](std::ostream& out) { out << text << '\n'; });
    return;
  }
  while (text.size() % 4) text += ' ';
  const size_t bin_padded = (bin.size() + 3) / 4 * 4;
  const uint64_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin_padded);
  if (total > 0xFFFFFFFFull) throw InputError(path_, "", "the scene is larger than a GLB can hold (4 GiB)");
  auto u32 = [](std::ostream& out, uint64_t v) {
    const uint32_t x = static_cast<uint32_t>(v);
    out.write(reinterpret_cast<const char*>(&x), 4);
  };
  write_file_atomic(path_, [&](std::ostream& out) {
    out.write("glTF", 4);
    u32(out, 2);
    u32(out, total);
    u32(out, text.size());
    u32(out, 0x4E4F534Au);  // JSON
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (bin.empty()) return;
    u32(out, bin_padded);
    u32(out, 0x004E4942u);  // BIN
    bin.resize(bin_padded, 0);
    out.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  });
}

}  // namespace animkit::detail
