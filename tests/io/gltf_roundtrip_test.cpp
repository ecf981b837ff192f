// Lossless glTF round trips: what a user brings in comes out. Each document is compared in a
// canonical form read without animkit (buffers and bufferViews dissolved: every accessor
// reference replaced by the accessor's properties and a digest of its elements, every image by
// a digest of its bytes), so that equal means "the same content", whatever the layout. On every
// shared glTF model a plain convert must change nothing but asset.generator; a verb that changes
// something may change only that; the Khronos validator must find no errors and no new warnings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

#include "animkit/core/error.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/scene/edit.h"
#include "test_support.h"

namespace animkit {
namespace {

using nlohmann::json;
using test::shell_quote;
using test::TempDir;
namespace fs = std::filesystem;

// A .gltf or .glb: its JSON and buffers (GLB BIN chunk, data URIs, files beside it).
struct Document {
  json j;
  std::vector<std::vector<unsigned char>> buffers;
  fs::path dir;

  static Document load(const std::string& path) {
    Document d;
    d.dir = fs::path(path).parent_path();
    const std::vector<unsigned char> b = test::read_bytes(path);
    std::vector<unsigned char> bin;
    if (b.size() >= 20 && std::memcmp(b.data(), "glTF", 4) == 0) {
      uint32_t jl;
      std::memcpy(&jl, b.data() + 12, 4);
      d.j = json::parse(b.begin() + 20, b.begin() + 20 + jl);
      const size_t at = 20 + jl;
      if (b.size() >= at + 8) {
        uint32_t bl;
        std::memcpy(&bl, b.data() + at, 4);
        bin.assign(b.begin() + at + 8, b.begin() + at + 8 + bl);
      }
    } else {
      d.j = json::parse(b.begin(), b.end());
    }
    for (const json& buf : d.j.value("buffers", json::array())) {
      if (!buf.contains("uri")) {
        d.buffers.push_back(bin);
        continue;
      }
      const std::string uri = buf["uri"];
      d.buffers.push_back(uri.rfind("data:", 0) == 0 ? test::base64_decode(uri.substr(uri.find(',') + 1))
                                                     : test::read_bytes((d.dir / uri).string()));
    }
    return d;
  }

  std::vector<unsigned char> view_bytes(size_t view) const {
    const json& v = j["bufferViews"][view];
    const auto& buf = buffers.at(v.value("buffer", 0));
    const size_t off = v.value("byteOffset", size_t(0)), len = v["byteLength"];
    return {buf.begin() + off, buf.begin() + off + len};
  }
};

std::string digest(const std::vector<unsigned char>& bytes) {  // FNV-1a 64 and the size
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return std::to_string(bytes.size()) + ":" + std::to_string(h);
}

size_t component_size(int ct) { return ct == 5120 || ct == 5121 ? 1 : ct == 5122 || ct == 5123 ? 2 : 4; }
size_t components(const std::string& t) {
  return t == "SCALAR" ? 1 : t == "VEC2" ? 2 : t == "VEC3" ? 3 : t == "VEC4" || t == "MAT2" ? 4 : t == "MAT3" ? 9 : 16;
}

// An accessor's properties without its place, and its elements' digest.
json canonical_accessor(const Document& d, size_t i) {
  json a = d.j["accessors"][i];
  const size_t elem = component_size(a["componentType"]) * components(a["type"]);
  const size_t count = a["count"];
  if (a.contains("bufferView")) {
    const std::vector<unsigned char> view = d.view_bytes(a["bufferView"]);
    const size_t stride = d.j["bufferViews"][a["bufferView"].get<size_t>()].value("byteStride", elem);
    const size_t off = a.value("byteOffset", size_t(0));
    std::vector<unsigned char> e;
    for (size_t k = 0; k < count; ++k) e.insert(e.end(), view.begin() + off + k * stride, view.begin() + off + k * stride + elem);
    a["elements"] = digest(e);
  }
  a.erase("bufferView");
  a.erase("byteOffset");
  if (a.contains("sparse"))
    for (const char* part : {"indices", "values"}) {
      json& p = a["sparse"][part];
      const std::vector<unsigned char> view = d.view_bytes(p["bufferView"]);
      const size_t n = a["sparse"]["count"].get<size_t>() *
                       (std::string(part) == "indices" ? component_size(p["componentType"]) : elem);
      const size_t off = p.value("byteOffset", size_t(0));
      p["elements"] = digest({view.begin() + off, view.begin() + off + n});
      p.erase("bufferView");
      p.erase("byteOffset");
    }
  return a;
}

json canonical(const Document& d) {
  json c = d.j;
  auto inline_accessor = [&](json& ref) { ref = canonical_accessor(d, ref.get<size_t>()); };
  if (c.contains("meshes"))
    for (json& mesh : c["meshes"])
      for (json& prim : mesh["primitives"]) {
      for (auto& kv : prim["attributes"].items()) inline_accessor(kv.value());
      if (prim.contains("indices")) inline_accessor(prim["indices"]);
      if (prim.contains("targets"))
        for (json& t : prim["targets"])
          for (auto& kv : t.items()) inline_accessor(kv.value());
    }
  if (c.contains("skins"))
    for (json& s : c["skins"])
      if (s.contains("inverseBindMatrices")) inline_accessor(s["inverseBindMatrices"]);
  if (c.contains("animations"))
    for (json& a : c["animations"])
      for (json& s : a["samplers"]) {
        inline_accessor(s["input"]);
        inline_accessor(s["output"]);
      }
  if (c.contains("images"))
    for (json& im : c["images"]) {
      std::vector<unsigned char> bytes;
      if (im.contains("bufferView"))
        bytes = d.view_bytes(im["bufferView"]);
      else if (const std::string uri = im["uri"]; uri.rfind("data:", 0) == 0)
        bytes = test::base64_decode(uri.substr(uri.find(',') + 1));
      else
        bytes = test::read_bytes((d.dir / uri).string());
      for (const char* k : {"bufferView", "uri", "mimeType"}) im.erase(k);
      im["bytes"] = digest(bytes);
    }
  for (const char* k : {"accessors", "bufferViews", "buffers"}) c.erase(k);
  c["asset"].erase("generator");
  return c;
}

// JSON pointers where a and b differ (numbers by value).
void differences(const json& a, const json& b, const std::string& at, std::vector<std::string>& out) {
  if (a.is_number() && b.is_number()) {
    if (a.get<double>() != b.get<double>()) out.push_back(at);
    return;
  }
  if (a.type() != b.type()) {
    out.push_back(at);
    return;
  }
  if (a.is_object()) {
    std::set<std::string> keys;
    for (auto& kv : a.items()) keys.insert(kv.key());
    for (auto& kv : b.items()) keys.insert(kv.key());
    for (const std::string& k : keys) {
      if (!a.contains(k) || !b.contains(k))
        out.push_back(at + "/" + k);
      else
        differences(a[k], b[k], at + "/" + k, out);
    }
  } else if (a.is_array()) {
    if (a.size() != b.size()) out.push_back(at + " (length)");
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) differences(a[i], b[i], at + "/" + std::to_string(i), out);
  } else if (a != b) {
    out.push_back(at);
  }
}

std::vector<std::string> differences(const std::string& in, const std::string& out) {
  std::vector<std::string> d;
  differences(canonical(Document::load(in)), canonical(Document::load(out)), "", d);
  return d;
}

std::string joined(const std::vector<std::string>& v, size_t max = 20) {
  std::string s;
  for (size_t i = 0; i < v.size() && i < max; ++i) s += v[i] + "\n";
  return s + (v.size() > max ? "... " + std::to_string(v.size() - max) + " more\n" : "");
}

std::vector<std::string> shared_models() {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(test::gltf_asset(""))) {
    const std::string ext = e.path().extension().string();
    if ((ext == ".gltf" || ext == ".glb") && e.path().string().find("malformed") == std::string::npos)
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

json validate(const std::string& file) {
  TempDir tmp;
  int code = -1;
  const std::string out = test::command_stdout("node " + shell_quote(test::source_path("tools/reference/validate.mjs")) +
                                                   " " + shell_quote(file) + " 2>" + shell_quote(tmp.file("err")),
                                               &code);
  if (code == 2) throw std::runtime_error("validator could not run: " + test::read_text(tmp.file("err")));
  return json::parse(out);
}

std::set<std::string> codes(const json& report, int severity) {
  std::set<std::string> s;
  for (const json& m : report["messages"])
    if (m["severity"] == severity) s.insert(m["code"].get<std::string>());
  return s;
}

TEST(GltfRoundTrip, EverySharedModelComesBackUnchangedButTheGenerator) {
  const std::vector<std::string> models = shared_models();
  ASSERT_GE(models.size(), 10u);
  TempDir dir;
  for (const std::string& in : models)
    for (const char* ext : {".glb", ".gltf"}) {
      SCOPED_TRACE(in + " -> " + ext);
      const std::string out = dir.file(fs::path(in).stem().string() + ext);
      save_gltf(load_scene(in), out);
      const std::vector<std::string> d = differences(in, out);
      EXPECT_TRUE(d.empty()) << joined(d);
      const json o = Document::load(out).j;
      EXPECT_EQ(o["asset"]["generator"].get<std::string>().rfind("animkit ", 0), 0u);
    }
}

TEST(GltfRoundTrip, TheValidatorFindsNoErrorsAndNoNewWarnings) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir dir;
  for (const std::string& in : shared_models()) {
    SCOPED_TRACE(in);
    const std::string out = dir.file(fs::path(in).stem().string() + ".glb");
    save_gltf(load_scene(in), out);
    const json before = validate(in), after = validate(out);
    EXPECT_EQ(after["numErrors"], 0) << after.dump(1);
    const std::set<std::string> was = codes(before, 1), now = codes(after, 1);
    for (const std::string& c : now) EXPECT_TRUE(was.count(c)) << "new warning " << c << "\n" << after.dump(1);
  }
}

// The Fox is CC-BY: its attribution, materials, texture and TEXCOORD_0 must survive any verb.
TEST(GltfRoundTrip, ScalingChangesOnlyLengths) {
  TempDir dir;
  const std::string in = test::gltf_asset("Fox.glb"), out = dir.file("fox.glb");
  const test::CommandResult r = test::run_cli("convert " + shell_quote(in) + " " + shell_quote(out) + " --scale 0.01");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> d = differences(in, out);
  ASSERT_FALSE(d.empty());
  for (const std::string& p : d) {
    const bool length = p.find("/translation") != std::string::npos || p.find("/attributes/POSITION") != std::string::npos ||
                        p.find("/inverseBindMatrices") != std::string::npos ||
                        (p.rfind("/animations/", 0) == 0 && p.find("/output/elements") != std::string::npos);
    EXPECT_TRUE(length) << p;
  }
  const json o = Document::load(out).j;
  EXPECT_EQ(o["asset"]["copyright"], Document::load(in).j["asset"]["copyright"]);
  EXPECT_TRUE(o["meshes"][0]["primitives"][0]["attributes"].contains("TEXCOORD_0"));
  EXPECT_EQ(o["materials"], Document::load(in).j["materials"]);
  // The replaced keys are gone, not left unreferenced beside the new ones.
  EXPECT_EQ(o["accessors"].size(), Document::load(in).j["accessors"].size());
}

TEST(GltfRoundTrip, ImagesBesideTheFileAreEmbedded) {
  TempDir dir;
  const std::string in = test::gltf_asset("MorphPrimitivesTest/MorphPrimitivesTest.gltf");
  const std::string out = dir.file("morph.gltf");
  save_gltf(load_scene(in), out);
  const json o = Document::load(out).j;
  ASSERT_EQ(o["images"].size(), 1u);
  EXPECT_FALSE(o["images"][0].contains("uri"));
  EXPECT_EQ(o["images"][0]["mimeType"], "image/jpeg");
  EXPECT_TRUE(differences(in, out).empty());  // the same bytes (the digest covers them)
}

// What animkit does not interpret: lights, cameras, extras, unknown extensions and attributes.
TEST(GltfRoundTrip, WhatAnimkitDoesNotModelSurvivesAnEdit) {
  TempDir dir;
  const std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0}, color = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1},
                           custom = {7, 8, 9};
  std::vector<unsigned char> bin(sizeof(float) * (pos.size() + color.size() + custom.size()));
  std::memcpy(bin.data(), pos.data(), 36);
  std::memcpy(bin.data() + 36, color.data(), 48);
  std::memcpy(bin.data() + 84, custom.data(), 12);
  json j = {
      {"asset", {{"version", "2.0"}, {"copyright", "(c) someone"}, {"extras", {{"pipeline", 3}}}}},
      {"extensionsUsed", {"KHR_lights_punctual", "VENDOR_unknown"}},
      {"extensions", {{"KHR_lights_punctual", {{"lights", {{{"type", "point"}, {"color", {1, 0.5, 0}}}}}}}}},
      {"scene", 0},
      {"scenes", {{{"name", "main"}, {"nodes", {0, 1, 2}}, {"extras", {{"s", 1}}}}}},
      {"nodes",
       {{{"name", "tri"}, {"mesh", 0}, {"translation", {1, 2, 3}}, {"extras", {{"note", "keep me"}}}},
        {{"name", "cam"}, {"camera", 0}},
        {{"name", "lamp"}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}, {"VENDOR_unknown", {{"x", 1}}}}}}}},
      {"cameras", {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}}},
      {"materials", {{{"name", "red"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 1}}}}, {"doubleSided", true}}}},
      {"meshes",
       {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"COLOR_0", 1}, {"_TEMPERATURE", 2}}}, {"material", 0}}}}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}},
        {{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteLength", 36}}, {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 84}, {"byteLength", 12}}}},
      {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64_encode(bin)}}}}};
  test::write_json(dir.file("in.gltf"), j);
  Scene s = load_scene(dir.file("in.gltf"));
  rotate_scene(s, z_up_to_y_up());  // moves the roots
  save_gltf(s, dir.file("out.glb"));
  const std::vector<std::string> d = differences(dir.file("in.gltf"), dir.file("out.glb"));
  for (const std::string& p : d) EXPECT_TRUE(p.rfind("/nodes/", 0) == 0 && (p.find("/rotation") != std::string::npos || p.find("/translation") != std::string::npos)) << p;
  EXPECT_FALSE(d.empty());
}

// Exit 0 means every number written is finite, also in the accessors animkit only carries over.
TEST(GltfRoundTrip, ANonFiniteNumberInACarriedAccessorIsAnError) {
  TempDir dir;
  const float nan = std::nanf("");
  const std::vector<float> data = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.5f, nan, 0.5f, 1, 1, 0};
  std::vector<unsigned char> bin(data.size() * 4);
  std::memcpy(bin.data(), data.data(), bin.size());
  json j = {{"asset", {{"version", "2.0"}}},
            {"nodes", {{{"mesh", 0}}}},
            {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}}}}}}}},
            {"accessors",
             {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
              {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC2"}}}},
            {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}, {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 24}}}},
            {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64_encode(bin)}}}}};
  test::write_json(dir.file("in.gltf"), j);
  test::expect_input_error([&] { save_gltf(load_scene(dir.file("in.gltf")), dir.file("out.glb")); },
                           {"in.gltf", "accessors[1]", "not finite"});
  EXPECT_FALSE(fs::exists(dir.file("out.glb")));
}

}  // namespace
}  // namespace animkit
