// Crafted files against each reader, class by class: wrapped offsets, declared sizes far beyond
// the bytes, deep nesting, escapes from the asset's folder, values beyond float, non-UTF-8 names.
// Each must be an InputError naming the file and the place, found before anything large is
// allocated. (tests/hostile/ runs the same classes through the CLI under a memory limit.)
#include "animkit/core/limits.h"
#include "animkit/core/text.h"
#include "animkit/io/asf.h"
#include "animkit/io/bvh.h"
#include "animkit/io/c3d.h"
#include "animkit/io/gltf.h"
#include "animkit/io/osim.h"
#include "animkit/io/trc.h"
#include "test_support.h"

namespace animkit::test {
namespace {

using nlohmann::json;

json simple_skin() { return read_json(gltf_asset("SimpleSkin.gltf")); }

std::string write_gltf(const TempDir& d, const json& j, const std::string& name = "m.gltf") {
  write_json(d.file(name), j);
  return d.file(name);
}

TEST(HostileGltf, OffsetsNearTwoToTheSixtyFourDoNotWrap) {
  TempDir d;
  for (const uint64_t off : {18446744073709551600ull, 18446744073709551615ull, 18446744073709551612ull - 12}) {
    json j = simple_skin();
    j["accessors"][1]["byteOffset"] = off;  // POSITION
    expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"m.gltf", "accessors[1]"});
  }
  json j = simple_skin();
  j["bufferViews"][1]["byteOffset"] = 18446744073709551600ull;
  expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"m.gltf", "bufferView"});
}

TEST(HostileGltf, HugeCountsFailBeforeAllocating) {
  TempDir d;
  for (const uint64_t count : {100000000ull, 134217728ull, 2147483648ull, 10000000000000000000ull}) {
    json j = simple_skin();
    j["accessors"][1]["count"] = count;
    expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"m.gltf", "accessors[1]"});
  }
  // Without a bufferView an accessor reads no bytes: 2^27 zeros would need gigabytes.
  json j = simple_skin();
  j["accessors"][1].erase("bufferView");
  j["accessors"][1]["count"] = 134217727;
  expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"m.gltf", "accessors[1]", "times the bytes read"});
  // Inverse bind matrices: 2^27 MAT4 (16 GiB as doubles).
  j = simple_skin();
  const int ibm = j["skins"][0]["inverseBindMatrices"];
  j["accessors"][ibm].erase("bufferView");
  j["accessors"][ibm]["count"] = 134217727;
  expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"m.gltf", "accessors[" + std::to_string(ibm) + "]"});
}

TEST(HostileGltf, ReusingOneAccessorManyTimesHitsTheDecodeBudget) {
  TempDir d;
  // A 40 MB buffer read by 600 morph targets: 24 GB decoded from a 40 MB file.
  json j;
  j["asset"] = {{"version", "2.0"}};
  const size_t n = 3'300'000;
  const std::vector<unsigned char> zeros(n * 12, 0);
  write_bytes(d.file("b.bin"), zeros);
  j["buffers"] = {{{"uri", "b.bin"}, {"byteLength", zeros.size()}}};
  j["bufferViews"] = {{{"buffer", 0}, {"byteLength", zeros.size()}}};
  j["accessors"] = {{{"bufferView", 0},
                     {"componentType", 5126},
                     {"count", n},
                     {"type", "VEC3"},
                     {"max", {0, 0, 0}},
                     {"min", {0, 0, 0}}}};
  json targets = json::array();
  for (int t = 0; t < 600; ++t) targets.push_back({{"POSITION", 0}});
  j["meshes"] = {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"targets", targets}}}}}};
  j["nodes"] = {{{"mesh", 0}}};
  expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"m.gltf", "meshes[0].primitives[0]", "MiB"});
}

TEST(HostileGltf, DeepJsonIsAnErrorNotAStackOverflow) {
  TempDir d;
  for (const char* open : {"[", "{\"a\":"}) {
    std::string text = read_text(gltf_asset("SimpleSkin.gltf"));
    std::string deep;
    for (int i = 0; i < 20000; ++i) deep += open;
    text.insert(text.find('{') + 1, "\"extras\": " + deep + "0");  // never closed: the depth is found first
    write_text(d.file("deep.gltf"), text);
    expect_input_error([&] { load_gltf(d.file("deep.gltf")); }, {"deep.gltf", "byte ", "nests deeper than 128"});
  }
}

// A glTF with its buffer beside it (b.bin), and a copy of that buffer outside the folder.
struct ExternalBuffer {
  TempDir root;
  std::string dir, model;
  json j;
  ExternalBuffer() {
    dir = root.file("asset");
    fs::create_directories(dir);
    fs::create_directories(root.file("outside"));
    j = simple_skin();
    const std::string uri = j["buffers"][0]["uri"];
    const std::vector<unsigned char> bytes = base64_decode(uri.substr(uri.find(',') + 1));
    write_bytes(dir + "/b.bin", bytes);
    write_bytes(root.file("outside/b.bin"), bytes);
    model = dir + "/m.gltf";
  }
  std::string with_uri(const std::string& uri, const std::string& kind = "buffers") {
    json k = j;
    if (kind == "buffers")
      k["buffers"][0]["uri"] = uri;
    else {
      k["buffers"][0]["uri"] = "b.bin";
      k["images"] = {{{"uri", uri}}};
    }
    write_json(model, k);
    return model;
  }
};

TEST(HostileGltf, UrisStayInsideTheAssetsFolder) {
  ExternalBuffer e;
  EXPECT_NO_THROW(load_gltf(e.with_uri("b.bin")));
  EXPECT_NO_THROW(load_gltf(e.with_uri("./sub/../b.bin")));
  const std::string outside = e.root.file("outside/b.bin");
  fs::create_symlink(outside, e.dir + "/link.bin");
  for (const std::string& uri :
       {std::string("../outside/b.bin"), std::string("%2e%2e/outside/b.bin"), std::string("%2E%2E%2Foutside%2Fb.bin"),
        outside, std::string("link.bin"), std::string("../../../../../../etc/passwd")})
    expect_input_error([&] { load_gltf(e.with_uri(uri)); },
                       {"m.gltf", "buffers[0].uri", "outside the folder", "--allow-external-uris"});
  for (const std::string& uri :
       {std::string("file://") + outside, std::string("http://127.0.0.1:1/b.bin"), std::string("ftp://x/b.bin")})
    expect_input_error([&] { load_gltf(e.with_uri(uri)); }, {"m.gltf", "buffers[0].uri", "no \""});
  expect_input_error([&] { load_gltf(e.with_uri("../outside/b.bin", "images")); },
                     {"images[0].uri", "outside the folder"});
  // The option admits files outside (after resolving), never other schemes.
  GltfReadOptions trusted;
  trusted.allow_external_uris = true;
  EXPECT_NO_THROW(load_gltf(e.with_uri("../outside/b.bin"), trusted));
  EXPECT_NO_THROW(load_gltf(e.with_uri("link.bin"), trusted));
  expect_input_error([&] { load_gltf(e.with_uri("http://127.0.0.1:1/b.bin"), trusted); }, {"buffers[0].uri"});
  // The embedded form does not care where it lies.
  EXPECT_NO_THROW(load_gltf(gltf_asset("SimpleSkin.gltf")));
}

TEST(HostileGltf, ByteLengthMustMatchTheExternalFileBeforeItIsRead) {
  ExternalBuffer e;
  json k = e.j;
  k["buffers"][0]["uri"] = "b.bin";
  k["buffers"][0]["byteLength"] = 1000000;
  write_json(e.model, k);
  expect_input_error([&] { load_gltf(e.model); }, {"buffers[0].byteLength", "has 168 bytes"});
}

TEST(HostileGltf, NumbersBeyondFloatAreErrors) {
  TempDir d;
  json j = simple_skin();
  j["nodes"][0]["translation"] = {1e39, 0, 0};
  expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"nodes[0].translation", "single-precision"});
  j = simple_skin();
  j["nodes"][0]["matrix"] = {1e300, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"nodes[0].matrix"});
}

TEST(HostileGltf, NodeChainsDeeperThanTheLimitAreErrors) {
  TempDir d;
  for (const int n : {limits::kMaxHierarchyDepth, limits::kMaxHierarchyDepth + 1}) {
    json j;
    j["asset"] = {{"version", "2.0"}};
    json nodes = json::array();
    for (int i = 0; i < n; ++i) {
      json node = {{"name", "n" + std::to_string(i)}};
      if (i + 1 < n) node["children"] = {i + 1};
      nodes.push_back(node);
    }
    j["nodes"] = nodes;
    if (n == limits::kMaxHierarchyDepth) {
      EXPECT_EQ(load_gltf(write_gltf(d, j)).nodes.size(), static_cast<size_t>(n));
    } else {
      expect_input_error([&] { load_gltf(write_gltf(d, j)); }, {"m.gltf", "nodes[1024]", "deeper than 1024"});
    }
  }
}

std::string bvh_chain(int depth) {
  std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int i = 1; i < depth; ++i)
    s += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int i = 0; i < depth; ++i) s += "}\n";
  s += "MOTION\nFrames: 1\nFrame Time: 0.0333333\n";
  for (int i = 0; i < depth; ++i) s += "0 0 0 ";
  return s + "\n";
}

TEST(HostileBvh, DeepNestingIsAnErrorNamingTheLine) {
  const std::string ok = bvh_chain(limits::kMaxHierarchyDepth);
  EXPECT_EQ(parse_bvh(ok.data(), ok.size(), "ok.bvh").joints.size(), static_cast<size_t>(limits::kMaxHierarchyDepth));
  const std::string deep = bvh_chain(20000);
  expect_input_error([&] { parse_bvh(deep.data(), deep.size(), "deep.bvh"); },
                     {"deep.bvh", "line ", "deeper than 1024"});
}

TEST(HostileBvh, ValuesBeyondFloatAreErrors) {
  std::string s = bvh_chain(2);
  s.replace(s.rfind("0 0 0 0 0 0"), 11, "0 0 0 0 1e300 0");
  expect_input_error([&] { parse_bvh(s.data(), s.size(), "big.bvh"); },
                     {"big.bvh", "line ", "1e300", "single precision"});
  std::string o = bvh_chain(2);
  o.replace(o.find("OFFSET 0 1 0"), 12, "OFFSET 0 4e38 0");
  expect_input_error([&] { parse_bvh(o.data(), o.size(), "big.bvh"); }, {"big.bvh", "line 8"});
}

TEST(HostileBvh, Latin1NamesAreTranscodedWithOneWarning) {
  std::string s = bvh_chain(3);
  s.replace(s.find("j1"), 2, "Gel\xe9nk");
  s.replace(s.find("j2"), 2,
            "H\xfc"
            "fte");
  WarningCapture w;
  const BvhData b = parse_bvh(s.data(), s.size(), "latin1.bvh");
  EXPECT_EQ(b.joints[1].name, "Gel\xc3\xa9nk");
  EXPECT_EQ(b.joints[2].name,
            "H\xc3\xbc"
            "fte");
  for (const BvhJoint& j : b.joints) EXPECT_TRUE(is_valid_utf8(j.name));
  ASSERT_EQ(w.messages().size(), 1u);
  EXPECT_TRUE(contains(w.messages()[0], "latin1.bvh")) << w.messages()[0];
}

TEST(HostileTrc, AMillionMarkerNamesWithShortFramesAreRefused) {
  std::string s =
      "PathFileType\t4\t(X/Y/"
      "Z)\tm.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t1000\t1000000\tmm\nFrame#\tTime";
  for (int i = 0; i < 1000000; ++i) s += "\tM\t\t";
  s += "\n\t\tX1\tY1\tZ1\n";
  for (int f = 1; f <= 1000; ++f) s += std::to_string(f) + "\t" + std::to_string(f / 100.0) + "\n";
  expect_input_error([&] { parse_trc(s.data(), s.size(), "m.trc"); }, {"m.trc", "line ", "marker slot per byte"});
}

TEST(HostileTrc, Latin1MarkerNames) {
  const std::string s =
      "PathFileType\t4\t(X/Y/Z)\tm.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t1\t1\tmm\n"
      "Frame#\tTime\tSch\xfc"
      "ssel\t\t\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n";
  WarningCapture w;
  const MarkerTrajectories m = parse_trc(s.data(), s.size(), "m.trc");
  ASSERT_EQ(m.names.size(), 1u);
  EXPECT_EQ(m.names[0], "Sch\xc3\xbcssel");
  EXPECT_EQ(w.messages().size(), 1u);
}

TEST(HostileC3d, ParameterDimensionsCannotOverflow) {
  // A valid 512-byte header and a parameter section whose one parameter declares 255 dimensions
  // of 255 (255^255 elements: wraps any size_t).
  std::vector<unsigned char> f(3 * 512, 0);
  f[0] = 2;
  f[1] = 0x50;
  f[2] = 1;   // one point
  f[16] = 3;  // data block
  const float rate = 100;
  std::memcpy(&f[20], &rate, 4);
  const float scale = -1;
  std::memcpy(&f[12], &scale, 4);
  size_t p = 512;
  f[p + 2] = 1, f[p + 3] = 84;  // one block, Intel
  p += 4;
  f[p] = 5, f[p + 1] = static_cast<unsigned char>(-1);  // group 1 "POINT"
  std::memcpy(&f[p + 2], "POINT", 5);
  f[p + 7] = 3, f[p + 8] = 0, f[p + 9] = 0;  // next, description length
  p += 10;
  f[p] = 4, f[p + 1] = 1;
  std::memcpy(&f[p + 2], "USED", 4);
  f[p + 6] = 250, f[p + 7] = 0;  // next
  f[p + 8] = 2;                  // int16
  f[p + 9] = 255;                // dimensions
  for (int k = 0; k < 255 && p + 10 + k < 1024; ++k) f[p + 10 + k] = 255;
  expect_input_error([&] { parse_c3d(f.data(), f.size(), "m.c3d"); }, {"m.c3d", "byte ", "parameter USED"});
}

// An ASF: `n` bones, each with three rotation dof; `hierarchy` its :hierarchy lines (default: a
// chain b0 → b1 → … from the root).
std::string asf_text(int n, const std::string& hierarchy = "", const std::string& bone_extra = "") {
  std::string s =
      ":version 1.10\n:units\n  length 1\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n"
      "  position 0 0 0\n  orientation 0 0 0\n:bonedata\n";
  for (int i = 0; i < n; ++i)
    s += "  begin\n    name b" + std::to_string(i) + "\n    direction 0 1 0\n    length 1\n    axis 0 0 0 XYZ\n" +
         bone_extra + "    dof rx ry rz\n    limits (-inf inf) (-10 10)\n           (0 1)\n  end\n";
  s += ":hierarchy\n  begin\n";
  if (!hierarchy.empty()) {
    s += hierarchy;
  } else if (n > 0) {
    s += "  root b0\n";
    for (int i = 1; i < n; ++i) s += "  b" + std::to_string(i - 1) + " b" + std::to_string(i) + "\n";
  }
  return s + "  end\n";
}

AsfData asf_of(const std::string& text, const std::string& name = "m.asf") {
  return parse_asf(text.data(), text.size(), name);
}

TEST(HostileAsf, DeepHierarchiesAreErrorsNotStackOverflows) {
  // root + 1022 bones + the last one's end node: 1024 levels, the limit.
  const Scene ok = asf_to_scene(asf_of(asf_text(limits::kMaxHierarchyDepth - 2)), nullptr);
  EXPECT_EQ(ok.nodes.size(), static_cast<size_t>(limits::kMaxHierarchyDepth));
  expect_input_error([&] { asf_of(asf_text(limits::kMaxHierarchyDepth - 1)); },
                     {"m.asf", "line ", "deeper than 1024", "\"b1022\""});
  expect_input_error([&] { asf_of(asf_text(20000)); }, {"m.asf", "line ", "deeper than 1024"});
  // A hundred thousand bones side by side are fine (no recursion, linear time).
  std::string flat = "  root";
  for (int i = 0; i < 100000; ++i) flat += " b" + std::to_string(i);
  EXPECT_EQ(asf_of(asf_text(100000, flat + "\n")).root_children.size(), 100000u);
}

TEST(HostileAsf, CyclesSecondParentsAndUndefinedBonesAreNamed) {
  expect_input_error([&] { asf_of(asf_text(3, "  root b0\n  b0 b1\n  b1 b2\n  b2 b1\n")); },
                     {"m.asf", "line ", "bone \"b1\" has two parents: \"b0\" (line "});
  expect_input_error([&] { asf_of(asf_text(3, "  root b0\n  b1 b2\n  b2 b1\n")); },
                     {"m.asf", "line ", "\"b1\" → \"b2\"", "form a cycle"});
  expect_input_error([&] { asf_of(asf_text(2, "  root b0\n  b1 b1\n")); }, {"line ", "its own parent"});
  expect_input_error([&] { asf_of(asf_text(2, "  root b0\n  b0 b7\n")); },
                     {"m.asf", "line ", "no bone named \"b7\"", "not in :bonedata"});
  expect_input_error([&] { asf_of(asf_text(2, "  root b0\n  b0 root\n")); }, {"line ", "the root cannot be a child"});
  expect_input_error([&] { asf_of(asf_text(2, "  root b0\n")); }, {"m.asf", "bone \"b1\" is not attached"});
  std::string unended = asf_text(2);
  unended.erase(unended.rfind("  end"));
  expect_input_error([&] { asf_of(unended); }, {"m.asf", ":hierarchy has no \"end\""});
}

TEST(HostileAsf, UnknownKeywordsAndMismatchedCountsAreNamed) {
  expect_input_error([&] { asf_of(asf_text(1, "", "    lenght 2\n")); },
                     {"m.asf", "line 16", "unknown keyword \"lenght\" in bone \"b0\""});
  std::string t = asf_text(1);
  expect_input_error([&] { asf_of(std::string(t).replace(t.find("axis XYZ"), 8, "axis XYW")); },
                     {"line 7", "rotation order"});
  expect_input_error([&] { asf_of(std::string(t).replace(t.find("  angle deg"), 11, "  time 1")); },
                     {"line 4", "unknown unit \"time\""});
  expect_input_error([&] { asf_of(std::string(t).replace(t.find("dof rx ry rz"), 12, "dof rx ry rx")); },
                     {"line ", "dof rx listed twice"});
  expect_input_error([&] { asf_of(std::string(t).replace(t.find("           (0 1)\n"), 17, "")); },
                     {"line ", "3 (min max) pairs", "only 2 before \"end\""});
  expect_input_error([&] { asf_of(std::string(t).replace(t.find("(0 1)"), 5, "(0 1) (2 3)")); },
                     {"line ", "more than 3 (min max) pairs"});
  expect_input_error([&] { asf_of(std::string(t).replace(t.find("  end\n:hier"), 6, "")); },
                     {"line 11", "has no \"end\""});
  // Unknown top-level sections are skipped with one warning.
  WarningCapture w;
  std::string skin = t;
  for (int i = 0; i < 1000; ++i) skin += ":skin s" + std::to_string(i) + ".obj\n  whatever (1 2)\n";
  EXPECT_EQ(asf_of(skin).bones.size(), 1u);
  EXPECT_EQ(w.messages().size(), 1u);
}

TEST(HostileAsf, NonFiniteNumbersAreErrors) {
  const std::string t = asf_text(1);
  for (const char* bad : {"nan", "inf", "1e39", "1e400", "0x10", "--1"})
    expect_input_error(
        [&] { asf_of(std::string(t).replace(t.find("length 1\n    axis"), 8, "length " + std::string(bad))); },
        {"m.asf", "line 14", bad});
  expect_input_error([&] { asf_of(std::string(t).replace(t.find("(-10 10)"), 8, "(-10 nan)")); },
                     {"line ", "\"nan\" is not a number, -inf or inf"});
  expect_input_error([&] { asf_of(std::string(t).replace(t.find("direction 0 1 0"), 15, "direction 0 1e39 0")); },
                     {"line 13", "1e39"});
}

TEST(HostileAmc, CountsNamesAndNumbersAreChecked) {
  const AsfData a = asf_of(asf_text(2));
  auto amc = [&](const std::string& s) { return parse_amc(s.data(), s.size(), a, "m.amc"); };
  const std::string ok = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nb0 1 2 3\nb1 4 5 6\n";
  EXPECT_EQ(amc(ok).frame_count(), 1);
  expect_input_error([&] { amc(std::string(ok).replace(ok.find("b1 4 5 6"), 8, "b1 4 5")); },
                     {"m.amc", "line 6", "bone \"b1\" has 3 degree(s) of freedom (dof rx ry rz), the line has 2"});
  expect_input_error([&] { amc(std::string(ok).replace(ok.find("b1 4 5 6"), 8, "b9 4 5 6")); },
                     {"m.amc", "line 6", "no bone named \"b9\"", "\"b1\"", "m.asf"});
  expect_input_error([&] { amc(ok + "b1 1 1 1\n"); }, {"line 7", "appears twice in frame 1"});
  expect_input_error([&] { amc(ok + "3\n"); }, {"line 7", "frame 3 follows frame 1"});
  expect_input_error([&] { amc(ok + "2\n:RADIANS\n"); }, {"line 8", "after the first frame"});
  expect_input_error([&] { amc("root 0 0 0 0 0 0\n1\n"); }, {"line 1", "before the first frame number"});
  expect_input_error([&] { amc(":FULLY-SPECIFIED\n"); }, {"m.amc", "no frames"});
  expect_input_error([&] { amc("1\n99999999999\n"); }, {"line 2", "too large"});
  for (const char* bad : {"nan", "-inf", "1e39", "1e300", "0x10", "1,5"})
    expect_input_error([&] { amc(std::string(ok).replace(ok.find("b0 1 2 3"), 8, "b0 1 " + std::string(bad) + " 3")); },
                       {"m.amc", "line 5", bad});
  // Translations that overflow float only when added up are found when the scene is made.
  const std::string far = "1\nroot 3e38 0 0 0 0 0\nb0 0 0 0\nb1 0 0 0\n";
  std::string shifted = asf_text(2);
  shifted.replace(shifted.find("position 0 0 0"), 14, "position 3e38 0 0");
  const AsfData sa = asf_of(shifted);
  const AmcData m = parse_amc(far.data(), far.size(), sa, "far.amc");
  expect_input_error([&] { asf_to_scene(sa, &m); }, {"far.amc", "line 1", "\"root\"", "single precision"});
}

TEST(HostileAmc, HeldFramesCannotOutgrowTheFile) {
  // 2000 bones (6006 columns) and 200000 frames that list no bone: each would hold the
  // previous frame's 6006 values, 9.6 GB from 1.3 MB. Refused at the frame where the values
  // pass one per byte of the file, having allocated little.
  std::string flat = "  root";
  for (int i = 0; i < 2000; ++i) flat += " b" + std::to_string(i);
  const AsfData a = asf_of(asf_text(2000, flat + "\n"), "big.asf");
  std::string frames;
  for (int f = 1; f <= 200000; ++f) frames += std::to_string(f) + "\n";
  expect_input_error([&] { parse_amc(frames.data(), frames.size(), a, "m.amc"); },
                     {"m.amc", "line ", "more values than one per byte"});
}

TEST(HostileAmc, AMissingSkeletonNamesThePathsTriedAndTheOption) {
  TempDir d;
  write_text(d.file("07_12.amc"), "1\nroot 0 0 0 0 0 0\n");
  expect_input_error([&] { load_acclaim_scene(d.file("07_12.amc")); },
                     {d.file("07_12.amc"), d.file("07.asf"), d.file("07_12.asf"), "--asf"});
  write_text(d.file("07.asf"), asf_text(0));
  EXPECT_EQ(load_acclaim_scene(d.file("07_12.amc")).clips.size(), 1u);
  // Named explicitly, a missing ASF is named.
  expect_input_error([&] { load_acclaim_scene(d.file("07_12.amc"), d.file("nope.asf")); }, {d.file("nope.asf")});
}

TEST(HostileAsf, Latin1BoneNamesMatchInBothFiles) {
  std::string t = asf_text(2);
  for (size_t at; (at = t.find("b1")) != std::string::npos;) t.replace(at, 2, "Gel\xe9nk");
  WarningCapture w;
  const AsfData a = asf_of(t);
  EXPECT_EQ(a.bones[1].name, "Gel\xc3\xa9nk");
  const std::string m = "1\nroot 0 0 0 0 0 0\nGel\xe9nk 1 2 3\n";
  EXPECT_EQ(parse_amc(m.data(), m.size(), a, "m.amc").values[9], 1);
  EXPECT_EQ(w.messages().size(), 1u);  // the ASF's, once
}

TEST(HostileOsim, ChildFirstJointListsLoadInLinearTime) {
  // 1000 bodies in a chain, the joints listed child first (the worst order for a repeated scan).
  const int n = 1000;
  std::string bodies, joints;
  for (int i = 0; i < n; ++i) bodies += "<Body name=\"b" + std::to_string(i) + "\"/>";
  for (int i = n - 1; i >= 0; --i)
    joints += "<WeldJoint name=\"j" + std::to_string(i) + "\"><socket_parent_frame>" +
              (i == 0 ? std::string("/ground") : "/bodyset/b" + std::to_string(i - 1)) +
              "</socket_parent_frame><socket_child_frame>/bodyset/b" + std::to_string(i) +
              "</socket_child_frame></WeldJoint>";
  const std::string text = "<OpenSimDocument Version=\"40000\"><Model name=\"chain\"><BodySet><objects>" + bodies +
                           "</objects></BodySet><JointSet><objects>" + joints +
                           "</objects></JointSet></Model></OpenSimDocument>";
  const OsimModel m = parse_osim(text.data(), text.size(), "chain.osim");
  const Scene s = osim_to_scene(m, "chain.osim");
  ASSERT_EQ(s.nodes.size(), static_cast<size_t>(n));
  for (int i = 1; i < n; ++i) EXPECT_EQ(s.nodes[s.nodes[i].parent].name, "b" + std::to_string(i - 1));
  // A cycle that never reaches the ground names a joint.
  const std::string cyc =
      "<OpenSimDocument Version=\"40000\"><Model><BodySet><objects><Body name=\"a\"/><Body "
      "name=\"b\"/></objects></BodySet>"
      "<JointSet><objects><WeldJoint "
      "name=\"ja\"><socket_parent_frame>/bodyset/b</socket_parent_frame><socket_child_frame>/bodyset/a</"
      "socket_child_frame></WeldJoint>"
      "<WeldJoint "
      "name=\"jb\"><socket_parent_frame>/bodyset/a</socket_parent_frame><socket_child_frame>/bodyset/b</"
      "socket_child_frame></WeldJoint>"
      "</objects></JointSet></Model></OpenSimDocument>";
  expect_input_error([&] { osim_to_scene(parse_osim(cyc.data(), cyc.size(), "cyc.osim"), "cyc.osim"); },
                     {"cyc.osim", "does not connect"});
}

}  // namespace
}  // namespace animkit::test
