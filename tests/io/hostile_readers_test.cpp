// Crafted files against each reader, class by class: wrapped offsets, declared sizes far beyond
// the bytes, deep nesting, escapes from the asset's folder, values beyond float, non-UTF-8 names.
// Each must be an InputError naming the file and the place, found before anything large is
// allocated. (tests/hostile/ runs the same classes through the CLI under a memory limit.)
#include "animkit/core/limits.h"
#include "animkit/core/text.h"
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
