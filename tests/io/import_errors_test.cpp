// Bad input to the glTF importer: every problem is an animkit::InputError naming the file and
// the place (JSON path or GLB byte offset); warnings for what is repaired; never a crash.
// Corrupt files are written into a temporary directory, never into the repository.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "../test_support.h"
#include "animkit/io/gltf.h"
#include "animkit/scene/pose.h"

namespace animkit {
namespace {

using test::contains;
using test::expect_input_error;
using test::TempDir;
using json = nlohmann::json;

// --- A tiny skinned, animated triangle built from JSON + a base64 data URI -------------------
//
// nodes: 0 "J0" (root joint) → 1 "J1" (joint, at y = 1); 2 "Mesh" (mesh 0, skin 0).
// accessors: 0 POSITION, 1 JOINTS_0 (u16), 2 WEIGHTS_0, 3 inverse binds, 4 key times, 5 rotations.
struct MiniGltf {
  static constexpr size_t kPos = 0, kJoints = 36, kWeights = 60, kIbm = 108, kTimes = 236, kRot = 248, kSize = 296;
  json j;
  std::vector<unsigned char> bin = std::vector<unsigned char>(kSize, 0);

  template <class T>
  void put(size_t offset, std::initializer_list<T> values) {
    size_t o = offset;
    for (T v : values) {
      std::memcpy(bin.data() + o, &v, sizeof(T));
      o += sizeof(T);
    }
  }

  MiniGltf() {
    put<float>(kPos, {0, 0, 0, 1, 0, 0, 0, 1, 0});
    put<uint16_t>(kJoints, {0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0});
    put<float>(kWeights, {1, 0, 0, 0, 1, 0, 0, 0, 0.5f, 0.5f, 0, 0});
    put<float>(kIbm, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});        // J0 at the origin
    put<float>(kIbm + 64, {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1});  // J1 at (0, 1, 0)
    put<float>(kTimes, {0, 0.5f, 1});
    put<float>(kRot, {0, 0, 0, 1, 0, 0, 0.38268343f, 0.92387953f, 0, 0, 0.70710678f, 0.70710678f});
    const std::vector<std::pair<size_t, size_t>> views = {{kPos, 36},  {kJoints, 24}, {kWeights, 48},
                                                          {kIbm, 128}, {kTimes, 12},  {kRot, 48}};
    j = {{"asset", {{"version", "2.0"}}},
         {"scene", 0},
         {"scenes", json::array({{{"nodes", {0, 2}}}})},
         {"nodes", json::array({{{"name", "J0"}, {"children", {1}}},
                                {{"name", "J1"}, {"translation", {0, 1, 0}}},
                                {{"name", "Mesh"}, {"mesh", 0}, {"skin", 0}}})},
         {"meshes",
          json::array({{{"primitives",
                         json::array({{{"attributes", {{"POSITION", 0}, {"JOINTS_0", 1}, {"WEIGHTS_0", 2}}}}})}}})},
         {"skins", json::array({{{"joints", {0, 1}}, {"inverseBindMatrices", 3}}})},
         {"animations",
          json::array(
              {{{"samplers", json::array({{{"input", 4}, {"output", 5}, {"interpolation", "LINEAR"}}})},
                {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}}})}}})},
         {"accessors", json::array({{{"bufferView", 0},
                                     {"componentType", 5126},
                                     {"count", 3},
                                     {"type", "VEC3"},
                                     {"min", {0, 0, 0}},
                                     {"max", {1, 1, 0}}},
                                    {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "VEC4"}},
                                    {{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}},
                                    {{"bufferView", 3}, {"componentType", 5126}, {"count", 2}, {"type", "MAT4"}},
                                    {{"bufferView", 4},
                                     {"componentType", 5126},
                                     {"count", 3},
                                     {"type", "SCALAR"},
                                     {"min", {0}},
                                     {"max", {1}}},
                                    {{"bufferView", 5}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}}})},
         {"bufferViews", json::array()},
         {"buffers", json::array()}};
    for (const auto& [off, len] : views)
      j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", off}, {"byteLength", len}});
  }

  std::string write(const TempDir& dir, const std::string& name = "mini.gltf") {
    j["buffers"] = json::array(
        {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64_encode(bin)}}});
    const std::string path = dir.file(name);
    test::write_json(path, j);
    return path;
  }
};

TEST(MiniGltf, TheUncorruptedFileLoadsAndPoses) {
  TempDir dir;
  MiniGltf g;
  const std::string path = g.write(dir);
  test::WarningCapture warnings;
  const Scene s = load_gltf(path);
  EXPECT_TRUE(warnings.messages().empty());
  ASSERT_EQ(s.nodes.size(), 3u);
  ASSERT_EQ(s.clips.size(), 1u);
  EXPECT_EQ(s.clips[0].tracks[0].interpolation, Interpolation::Linear);
  // Bind pose: positions unchanged.
  const PosedScene rest = test::rest_pose(s);
  EXPECT_TRUE(rest.meshes[0].primitives[0].positions.isApprox(s.meshes[0].primitives[0].positions, 1e-6f));
  // At t = 1, J1 is rotated 90° about z: vertex 2 = 0.5 · J0(p) + 0.5 · J1(p), J1(p) = (0, 1, 0) + R·0 = (0, 1, 0).
  PoseWorkspace ws;
  PosedScene p;
  pose_scene(s, &s.clips[0], 1.0f, {}, ws, p);
  EXPECT_TRUE(p.meshes[0].primitives[0].positions.row(2).isApprox(Eigen::RowVector3f(0, 1, 0), 1e-6f));
  // vertex 1 follows J1 only: (1, 0, 0) is (1, −1, 0) from J1, turned to (1, 1, 0), plus (0, 1, 0).
  EXPECT_TRUE(p.meshes[0].primitives[0].positions.row(1).isApprox(Eigen::RowVector3f(1, 2, 0), 1e-6f))
      << p.meshes[0].primitives[0].positions.row(1);
  // vertex 0 follows J0 only, which does not move.
  EXPECT_TRUE(p.meshes[0].primitives[0].positions.row(0).isZero(1e-6f));
}

TEST(BadInput, NaNKeyTime) {
  TempDir dir;
  MiniGltf g;
  g.put<float>(MiniGltf::kTimes, {0, std::numeric_limits<float>::quiet_NaN(), 1});
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); },
                     {path, "animations[0].samplers[0].input", "accessors[4]", "key time 1 is not finite"});
}

TEST(BadInput, NonIncreasingKeyTimes) {
  TempDir dir;
  MiniGltf g;
  g.put<float>(MiniGltf::kTimes, {0, 0.5f, 0.5f});
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); },
                     {path, "animations[0].samplers[0].input", "accessors[4]", "not strictly increasing at key 2"});
  MiniGltf h;
  h.put<float>(MiniGltf::kTimes, {1, 0.5f, 2});
  const std::string p2 = h.write(dir, "decreasing.gltf");
  expect_input_error([&] { load_gltf(p2); }, {p2, "samplers[0].input", "at key 1"});
}

TEST(BadInput, WrongOutputCount) {
  TempDir dir;
  MiniGltf g;
  g.j["accessors"][5]["count"] = 2;
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "animations[0].samplers[0].output", "accessors[5]",
                                                "expected 12 output values for 3 keys, got 8"});
}

TEST(BadInput, NaNOutputValue) {
  TempDir dir;
  MiniGltf g;
  g.put<float>(MiniGltf::kRot + 4 * 5, {std::numeric_limits<float>::infinity()});
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "samplers[0].output", "accessors[5]", "not finite"});
}

TEST(BadInput, JointIndexOutOfRange) {
  TempDir dir;
  MiniGltf g;
  g.put<uint16_t>(MiniGltf::kJoints + 8, {5});  // vertex 1, slot 0
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "meshes[0].primitives[0].attributes.JOINTS_0",
                                                "vertex 1 uses joint 5", "skin 0", "2 joints"});
}

TEST(BadInput, JointIndexOutOfRangeInAZeroWeightSlot) {
  // The spec requires every joint index to be valid, weight or not; a reader that skips zero
  // weights would still read garbage matrices in a SIMD kernel.
  TempDir dir;
  MiniGltf g;
  g.put<uint16_t>(MiniGltf::kJoints + 2 * 3, {300});  // vertex 0, slot 3 (weight 0)
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "JOINTS_0", "vertex 0 uses joint 300"});
}

TEST(BadInput, NegativeWeight) {
  TempDir dir;
  MiniGltf g;
  g.put<float>(MiniGltf::kWeights + 16, {1.5f, -0.5f});
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "meshes[0].primitives[0].attributes.WEIGHTS_0", "vertex 1"});
}

TEST(BadInput, WeightsNotSummingToOneAreNormalisedWithOneWarning) {
  TempDir dir;
  MiniGltf g;
  g.put<float>(MiniGltf::kWeights, {0.5f, 0, 0, 0});          // vertex 0: sum 0.5
  g.put<float>(MiniGltf::kWeights + 32, {0.3f, 0.3f, 0, 0});  // vertex 2: sum 0.6
  const std::string path = g.write(dir);
  test::WarningCapture warnings;
  const Scene s = load_gltf(path);
  ASSERT_EQ(warnings.messages().size(), 1u) << "one warning per file, not per vertex";
  const std::string& w = warnings.messages()[0];
  EXPECT_TRUE(contains(w, path)) << w;
  EXPECT_TRUE(contains(w, "2 vertex weight set(s)")) << w;
  EXPECT_TRUE(contains(w, "meshes[0].primitives[0] vertex 0")) << w;
  const Influences& inf = s.meshes[0].primitives[0].influences;
  for (size_t v = 0; v < 3; ++v) {
    float sum = 0;
    for (int k = 0; k < 4; ++k) sum += inf.weights[4 * v + k];
    EXPECT_NEAR(sum, 1.0f, 1e-6f) << v;
  }
  EXPECT_FLOAT_EQ(inf.weights[8], 0.5f);  // 0.3 / 0.6
  EXPECT_FLOAT_EQ(inf.weights[9], 0.5f);
  // Normalised weights reproduce the bind pose exactly.
  const PosedScene rest = test::rest_pose(s);
  EXPECT_TRUE(rest.meshes[0].primitives[0].positions.isApprox(s.meshes[0].primitives[0].positions, 1e-6f));
}

TEST(BadInput, AllZeroWeightsFollowTheFirstJoint) {
  TempDir dir;
  MiniGltf g;
  g.put<float>(MiniGltf::kWeights + 16, {0, 0, 0, 0});
  const std::string path = g.write(dir);
  test::WarningCapture warnings;
  const Scene s = load_gltf(path);
  EXPECT_EQ(warnings.messages().size(), 1u);
  EXPECT_FLOAT_EQ(s.meshes[0].primitives[0].influences.weights[4], 1.0f);
  EXPECT_TRUE(test::all_finite(test::rest_pose(s)));
}

TEST(BadInput, SkinJointNodeOutOfRange) {
  TempDir dir;
  MiniGltf g;
  g.j["skins"][0]["joints"] = {0, 9};
  const std::string path = g.write(dir);
  // tinygltf or animkit: either way an InputError that names the file.
  const std::string msg = expect_input_error([&] { load_gltf(path); }, {path});
  EXPECT_TRUE(contains(msg, "skins[0].joints[1]") || contains(msg, "JSON")) << msg;
}

TEST(BadInput, UnknownInterpolation) {
  TempDir dir;
  MiniGltf g;
  g.j["animations"][0]["samplers"][0]["interpolation"] = "SMOOTH";
  const std::string path = g.write(dir);
  const std::string msg = expect_input_error([&] { load_gltf(path); }, {path});
  EXPECT_TRUE(contains(msg, "animations[0].samplers[0]") || contains(msg, "interpolation")) << msg;
}

TEST(BadInput, ChannelTargetNodeOutOfRange) {
  TempDir dir;
  MiniGltf g;
  g.j["animations"][0]["channels"][0]["target"]["node"] = 17;
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "animations[0].channels[0].target.node", "17"});
}

TEST(BadInput, AnimatingAMatrixNode) {
  TempDir dir;
  MiniGltf g;
  g.j["nodes"][1].erase("translation");
  g.j["nodes"][1]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1};
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "animations[0].channels[0].target", "matrix"});
}

TEST(BadInput, WeightsChannelOnANodeWithoutMesh) {
  TempDir dir;
  MiniGltf g;
  g.j["animations"][0]["channels"][0]["target"]["path"] = "weights";
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "animations[0].channels[0].target", "no mesh"});
}

TEST(BadInput, TriangleIndexOutOfRange) {
  TempDir dir;
  MiniGltf g;
  g.bin.resize(MiniGltf::kSize + 8, 0);
  g.put<uint16_t>(MiniGltf::kSize, {0, 1, 3, 0});
  g.j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", MiniGltf::kSize}, {"byteLength", 6}});
  g.j["accessors"].push_back({{"bufferView", 6}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}});
  g.j["meshes"][0]["primitives"][0]["indices"] = 6;
  const std::string path = g.write(dir);
  expect_input_error([&] { load_gltf(path); }, {path, "meshes[0].primitives[0].indices", "index 3"});
}

// --- Accessor and buffer-view bounds on a real separate-file asset (SimpleMorph) ---------------

class SimpleMorphCopy : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* f : {"SimpleMorph.gltf", "simpleMorphGeometry.bin", "simpleMorphAnimation.bin"})
      test::fs::copy_file(test::gltf_asset(std::string("SimpleMorph/") + f), dir_.path() / f);
    json_ = test::read_json(dir_.file("SimpleMorph.gltf"));
  }
  std::string write(const json& j, const std::string& name = "edited.gltf") {
    test::write_json(dir_.file(name), j);
    return dir_.file(name);
  }
  TempDir dir_;
  json json_;
};

TEST_F(SimpleMorphCopy, UneditedCopyLoads) {
  const Scene s = load_gltf(write(json_));
  EXPECT_EQ(s.meshes[0].target_count(), 2u);
}

TEST_F(SimpleMorphCopy, BufferViewLongerThanItsBuffer) {
  json j = json_;
  j["bufferViews"][0]["byteLength"] = 10000;
  const std::string path = write(j);
  expect_input_error([&] { load_gltf(path); }, {path, "bufferViews[0]", "10000", "exceeds buffer 0", "116 bytes"});
}

TEST_F(SimpleMorphCopy, AccessorCountTooLarge) {
  json j = json_;
  j["accessors"][1]["count"] = 1000;
  const std::string path = write(j);
  expect_input_error([&] { load_gltf(path); }, {path, "accessors[1]", "bufferView 1", "108 bytes"});
  j = json_;
  j["accessors"][1]["count"] = 4000000000u;  // implausibly large: rejected before allocating
  const std::string p2 = write(j, "huge.gltf");
  expect_input_error([&] { load_gltf(p2); }, {p2, "accessors[1]"});
}

TEST_F(SimpleMorphCopy, AccessorByteOffsetPastTheView) {
  json j = json_;
  j["accessors"][2]["byteOffset"] = 100;
  const std::string path = write(j);
  expect_input_error([&] { load_gltf(path); }, {path, "accessors[2]", "bufferView 1"});
}

TEST_F(SimpleMorphCopy, AccessorIndexOutOfRange) {
  json j = json_;
  j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 42;
  std::string path = write(j);
  expect_input_error([&] { load_gltf(path); },
                     {path, "meshes[0].primitives[0].attributes.POSITION", "accessor index 42 out of range", "6"});
  j = json_;
  j["animations"][0]["samplers"][0]["input"] = 42;
  path = write(j, "sampler.gltf");
  expect_input_error([&] { load_gltf(path); }, {path, "animations[0].samplers[0].input", "accessor index 42"});
  j = json_;
  j["meshes"][0]["primitives"][0]["targets"][1]["POSITION"] = 6;
  path = write(j, "target.gltf");
  expect_input_error([&] { load_gltf(path); },
                     {path, "meshes[0].primitives[0].targets[1].POSITION", "accessor index 6"});
}

TEST_F(SimpleMorphCopy, BufferViewIndexOutOfRange) {
  json j = json_;
  j["accessors"][1]["bufferView"] = 42;
  const std::string path = write(j);
  expect_input_error([&] { load_gltf(path); }, {path, "accessors[1]", "bufferView 42 out of range"});
}

TEST_F(SimpleMorphCopy, WrongAccessorTypeForPositions) {
  json j = json_;
  j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 4;  // the SCALAR key times
  const std::string path = write(j);
  expect_input_error([&] { load_gltf(path); }, {path, "accessors[4]", "1 components", "needs 3"});
}

TEST_F(SimpleMorphCopy, MeshWeightsCountDiffersFromTargets) {
  json j = json_;
  j["meshes"][0]["weights"] = {0.5, 0.5, 0.5};
  const std::string path = write(j);
  expect_input_error([&] { load_gltf(path); }, {path, "meshes[0].weights", "3 weights for 2 morph targets"});
}

TEST_F(SimpleMorphCopy, MissingExternalBuffer) {
  TempDir lonely;
  const std::string path = lonely.file("SimpleMorph.gltf");
  test::fs::copy_file(test::gltf_asset("SimpleMorph/SimpleMorph.gltf"), path);
  expect_input_error([&] { load_gltf(path); }, {path, "buffers[0].uri", "simpleMorphGeometry.bin", "not found"});
  // Only the second buffer missing: the message names that one.
  test::fs::copy_file(test::gltf_asset("SimpleMorph/simpleMorphGeometry.bin"),
                      lonely.path() / "simpleMorphGeometry.bin");
  expect_input_error([&] { load_gltf(path); }, {path, "buffers[1].uri", "simpleMorphAnimation.bin"});
}

TEST_F(SimpleMorphCopy, NotJsonAtAll) {
  const std::string path = dir_.file("garbage.gltf");
  test::write_text(path, "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  expect_input_error([&] { load_gltf(path); }, {path, "JSON"});
  test::write_text(path, "{\"asset\": {\"version\": \"1.0\"}}");
  expect_input_error([&] { load_gltf(path); }, {path, "asset.version"});
}

TEST(BadInput, MissingFileAndDirectory) {
  TempDir dir;
  expect_input_error([&] { load_gltf(dir.file("nope.glb")); }, {dir.file("nope.glb"), "cannot open"});
  expect_input_error([&] { load_gltf(dir.path().string()); }, {"is a directory"});
}

// --- Truncated and corrupt GLB ----------------------------------------------------------------

class CorruptGlb : public ::testing::Test {
 protected:
  void SetUp() override { bytes_ = test::read_bytes(test::gltf_asset("CesiumMan.glb")); }
  std::string write(const std::vector<unsigned char>& b, const std::string& name) {
    const std::string path = dir_.file(name);
    test::write_bytes(path, b);
    return path;
  }
  void set_u32(std::vector<unsigned char>& b, size_t offset, uint32_t v) { std::memcpy(b.data() + offset, &v, 4); }
  uint32_t u32(size_t offset) const {
    uint32_t v;
    std::memcpy(&v, bytes_.data() + offset, 4);
    return v;
  }
  TempDir dir_;
  std::vector<unsigned char> bytes_;
};

TEST_F(CorruptGlb, TruncatedAtSeveralLengths) {
  ASSERT_GT(bytes_.size(), 1000u);
  struct Cut {
    size_t length;
    const char* where;
  };
  for (const Cut& c : {Cut{0, "byte 0"}, Cut{10, "byte 0"}, Cut{19, "byte 0"}, Cut{100, "byte 8"},
                       Cut{bytes_.size() / 2, "byte 8"}, Cut{bytes_.size() - 1, "byte 8"}}) {
    SCOPED_TRACE("length " + std::to_string(c.length));
    const std::string path = write(std::vector<unsigned char>(bytes_.begin(), bytes_.begin() + c.length),
                                   "cut" + std::to_string(c.length) + ".glb");
    const std::string msg = expect_input_error([&] { load_gltf(path); }, {path, c.where});
    if (c.length > 0) EXPECT_TRUE(contains(msg, "truncated")) << msg;
  }
}

TEST_F(CorruptGlb, HeaderLengthLargerThanTheFile) {
  auto b = bytes_;
  set_u32(b, 8, static_cast<uint32_t>(b.size() + 100));
  const std::string path = write(b, "long.glb");
  expect_input_error([&] { load_gltf(path); }, {path, "byte 8", std::to_string(b.size() + 100)});
}

TEST_F(CorruptGlb, HeaderLengthTooSmall) {
  auto b = bytes_;
  set_u32(b, 8, 12);
  const std::string path = write(b, "short.glb");
  expect_input_error([&] { load_gltf(path); }, {path, "byte 8"});
}

TEST_F(CorruptGlb, WrongVersion) {
  auto b = bytes_;
  set_u32(b, 4, 1);  // glTF 1.0's KHR_binary_glTF layout, not 2.0
  const std::string path = write(b, "v1.glb");
  expect_input_error([&] { load_gltf(path); }, {path, "byte 4", "version"});
}

TEST_F(CorruptGlb, JsonChunkLengthPastTheEnd) {
  auto b = bytes_;
  set_u32(b, 12, static_cast<uint32_t>(b.size() * 2));
  const std::string path = write(b, "json_chunk.glb");
  expect_input_error([&] { load_gltf(path); }, {path, "byte 12"});
}

TEST_F(CorruptGlb, FirstChunkNotJson) {
  auto b = bytes_;
  set_u32(b, 16, 0x004E4942);  // "BIN\0"
  const std::string path = write(b, "bin_first.glb");
  expect_input_error([&] { load_gltf(path); }, {path, "byte 16"});
}

TEST_F(CorruptGlb, BinChunkLengthPastTheEnd) {
  const size_t bin_header = 20 + u32(12);
  ASSERT_LT(bin_header + 8, bytes_.size());
  auto b = bytes_;
  set_u32(b, bin_header, static_cast<uint32_t>(b.size()));
  const std::string path = write(b, "bin_chunk.glb");
  expect_input_error([&] { load_gltf(path); }, {path, "byte " + std::to_string(bin_header)});
}

TEST_F(CorruptGlb, CorruptJsonInsideTheContainer) {
  auto b = bytes_;
  b[20] = '[';  // the JSON chunk no longer starts an object
  b[21] = '!';
  const std::string path = write(b, "json.glb");
  expect_input_error([&] { load_gltf(path); }, {path});
}

// Never a crash: cut anywhere, or with bytes flipped, a file either loads or throws InputError.
TEST_F(CorruptGlb, NeverACrashOnAnyTruncationOrBitFlip) {
  int loaded = 0, rejected = 0;
  auto attempt = [&](const std::vector<unsigned char>& b, const std::string& what) {
    try {
      const Scene s = load_gltf_from_memory(b.data(), b.size(), what);
      PoseWorkspace ws;
      PosedScene p;
      pose_scene(s, s.clips.empty() ? nullptr : &s.clips[0], 0.5f, {}, ws, p);
      ++loaded;
    } catch (const InputError& e) {
      EXPECT_TRUE(contains(e.what(), what)) << e.what();
      ++rejected;
    }
  };
  for (size_t len = 0; len < bytes_.size(); len += 4999)
    attempt(std::vector<unsigned char>(bytes_.begin(), bytes_.begin() + len), "cut" + std::to_string(len));
  const size_t json_len = u32(12);
  std::mt19937 rng(42);
  for (int i = 0; i < 60; ++i) {
    auto b = bytes_;
    const size_t at = 20 + rng() % json_len;  // inside the JSON chunk
    b[at] = static_cast<unsigned char>("0123456789-,:{}[]\"e."[rng() % 20]);
    attempt(b, "flip" + std::to_string(i));
  }
  EXPECT_GT(rejected, 90);
  std::printf("[ measured ] corrupted CesiumMan variants: %d loaded, %d rejected\n", loaded, rejected);
}

// --- Legacy (pre-2.0-final) channel target, unknown clip ---------------------------------------

TEST(BadInput, LegacyTargetIdChannelIsIgnoredWithAWarning) {
  const std::string path = test::gltf_asset("malformed/AnimatedTriangle_legacy_target_id.gltf");
  test::WarningCapture warnings;
  const Scene s = load_gltf(path);
  ASSERT_EQ(warnings.messages().size(), 1u);
  EXPECT_TRUE(contains(warnings.messages()[0], path)) << warnings.messages()[0];
  EXPECT_TRUE(contains(warnings.messages()[0], "ignored")) << warnings.messages()[0];
  ASSERT_EQ(s.clips.size(), 1u);
  EXPECT_TRUE(s.clips[0].tracks.empty());
  ASSERT_EQ(s.meshes.size(), 1u);
  PoseWorkspace ws;
  PosedScene p;
  pose_scene(s, &s.clips[0], 0.5f, {}, ws, p);  // an empty clip poses the rest pose
  EXPECT_EQ(test::max_pose_difference(p, test::rest_pose(s)), 0.0);
}

TEST(BadInput, UnknownClipName) {
  const std::string path = test::gltf_asset("Fox.glb");
  const Scene s = load_gltf(path);
  expect_input_error([&] { s.find_clip("Dance"); }, {path, "--clip Dance", "\"Survey\"", "\"Walk\"", "\"Run\""});
  EXPECT_EQ(s.find_clip("Run"), 2);
}

}  // namespace
}  // namespace animkit
