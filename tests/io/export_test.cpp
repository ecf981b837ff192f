// glTF export (save_gltf) round trips, the Khronos validator on the demo file, OBJ output.
#include <gtest/gtest.h>

#include <sstream>

#include "../test_support.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/io/obj.h"
#include "animkit/scene/cage_rig.h"
#include "animkit/scene/pose.h"
#include "animkit/scene/procedural_character.h"

namespace animkit {
namespace {

using test::contains;
using test::shell_quote;
using test::TempDir;

// Poses both scenes with each of their clips at several times, returns the largest difference.
double max_difference_over_clips(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.clips.size(), b.clips.size());
  double worst = test::max_pose_difference(test::rest_pose(a), test::rest_pose(b));
  for (size_t ci = 0; ci < std::min(a.clips.size(), b.clips.size()); ++ci) {
    const Clip& ca = a.clips[ci];
    PoseWorkspace wa, wb;
    PosedScene pa, pb;
    for (int i = -1; i <= 11; ++i) {
      const float t = ca.start_time() + ca.duration() * (i / 10.0f) + 0.0013f;
      pose_scene(a, &ca, t, {}, wa, pa);
      pose_scene(b, &b.clips[ci], t, {}, wb, pb);
      worst = std::max(worst, test::max_pose_difference(pa, pb));
    }
  }
  return worst;
}

TEST(GltfExport, ProceduralCharacterRoundTripsAsGlbAndGltf) {
  const Scene original = make_procedural_character();
  TempDir dir;
  for (const char* name : {"character.glb", "character.gltf"}) {
    SCOPED_TRACE(name);
    const std::string path = dir.file(name);
    save_gltf(original, path);
    const Scene back = load_gltf(path);
    EXPECT_EQ(back.nodes.size(), original.nodes.size());
    for (size_t i = 0; i < back.nodes.size(); ++i) {
      EXPECT_EQ(back.nodes[i].name, original.nodes[i].name);
      EXPECT_EQ(back.nodes[i].parent, original.nodes[i].parent);
    }
    ASSERT_EQ(back.skins.size(), 1u);
    EXPECT_EQ(back.skins[0].joints, original.skins[0].joints);
    ASSERT_EQ(back.meshes.size(), 1u);
    EXPECT_EQ(back.meshes[0].primitives[0].vertex_count(), original.meshes[0].primitives[0].vertex_count());
    EXPECT_EQ(back.meshes[0].primitives[0].indices, original.meshes[0].primitives[0].indices);
    ASSERT_EQ(back.meshes[0].target_count(), 1u);
    EXPECT_EQ(back.meshes[0].primitives[0].targets[0].name, "Breathe");
    EXPECT_EQ(back.meshes[0].primitives[0].targets[0].indices, original.meshes[0].primitives[0].targets[0].indices);
    ASSERT_EQ(back.clips.size(), 1u);
    EXPECT_EQ(back.clips[0].name, "Walk");
    ASSERT_EQ(back.clips[0].tracks.size(), original.clips[0].tracks.size());
    for (size_t i = 0; i < back.clips[0].tracks.size(); ++i) {
      EXPECT_EQ(back.clips[0].tracks[i].interpolation, original.clips[0].tracks[i].interpolation) << i;
      EXPECT_EQ(back.clips[0].tracks[i].path, original.clips[0].tracks[i].path) << i;
      EXPECT_EQ(back.clips[0].tracks[i].times, original.clips[0].tracks[i].times) << i;
    }
    EXPECT_LE(max_difference_over_clips(original, back), 1e-6);
  }
}

class ExportRoundTrip : public ::testing::TestWithParam<const char*> {};

// Real assets through save_gltf and back: matrix nodes, STEP/CUBICSPLINE samplers, morph
// weights animation, several primitives.
TEST_P(ExportRoundTrip, PosesIdentically) {
  const Scene original = load_gltf(test::gltf_asset(GetParam()));
  TempDir dir;
  const std::string path = dir.file("out.glb");
  save_gltf(original, path);
  const Scene back = load_gltf(path);
  const double diag = test::bbox_diagonal(test::rest_pose(original));
  EXPECT_LE(max_difference_over_clips(original, back), 1e-6 * std::max(1.0, diag));
  EXPECT_EQ(dir.list(), std::vector<std::string>{"out.glb"}) << "no temporary files left behind";
}

INSTANTIATE_TEST_SUITE_P(Assets, ExportRoundTrip,
                         ::testing::Values("CesiumMan.glb", "BoxAnimated.gltf", "blender/blender_arm_cubic.glb",
                                           "AnimatedMorphCube/AnimatedMorphCube.gltf",
                                           "MorphPrimitivesTest/MorphPrimitivesTest.gltf"),
                         [](const auto& info) {
                           std::string n = info.param;
                           n = n.substr(n.rfind('/') + 1);
                           return n.substr(0, n.find('.'));
                         });

TEST(GltfExport, RejectsOtherExtensionsAndUnwritableDirectories) {
  const Scene s = make_procedural_character();
  TempDir dir;
  test::expect_input_error([&] { save_gltf(s, dir.file("x.fbx")); }, {"x.fbx", ".glb, .gltf or .vrm"});
  const std::string missing = dir.file("no/such/dir/x.glb");
  test::expect_input_error([&] { save_gltf(s, missing); }, {missing, "cannot write"});
  EXPECT_TRUE(dir.list().empty());
}

nlohmann::json validate(const std::string& file) {
  TempDir tmp;
  const std::string cmd =
      "node " + shell_quote(test::source_path("tools/reference/validate.mjs")) + " " + shell_quote(file);
  int code = -1;
  const std::string out = test::command_stdout(cmd + " 2>" + shell_quote(tmp.file("err")), &code);
  if (code == 2) throw std::runtime_error("validator could not run: " + test::read_text(tmp.file("err")));
  return nlohmann::json::parse(out);
}

TEST(KhronosValidator, DemoGlbHasNoErrorsAndNoWarnings) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir dir;
  const test::CommandResult r = test::run_cli("demo --out " + shell_quote(dir.path().string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json v = validate(dir.file("character.glb"));
  EXPECT_EQ(v["numErrors"], 0) << v.dump(1);
  EXPECT_EQ(v["numWarnings"], 0) << v.dump(1);
  EXPECT_EQ(v["truncated"], false);
}

TEST(KhronosValidator, EmbeddedGltfExportHasNoErrors) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir dir;
  save_gltf(make_procedural_character(), dir.file("character.gltf"));
  const nlohmann::json v = validate(dir.file("character.gltf"));
  EXPECT_EQ(v["numErrors"], 0) << v.dump(1);
  EXPECT_EQ(v["numWarnings"], 0) << v.dump(1);
}

// A cage rig (scene/cage_rig.h): the binding lives in node extras, the keyed cage in morph
// targets and a weights animation, so the file is plain valid glTF.
TEST(KhronosValidator, CageRigHasNoErrorsAndNoWarnings) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  CagePoints cage, mesh;
  CageFaces cf, mf;
  box_cage(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), 2, cage, cf);
  box_cage(Eigen::Vector3d(-0.5, -0.5, -0.5), Eigen::Vector3d(0.5, 0.5, 0.5), 3, mesh, mf);
  std::vector<uint32_t> tris(mf.data(), mf.data() + mf.size());
  const CagePoints bent =
      (cage * Eigen::Vector3d(1.3, 1.0, 0.8).asDiagonal()).rowwise() + Eigen::RowVector3d(0.2, 0, 0);
  const Scene rig = make_cage_rig(mesh.cast<float>(), tris, cage, cf, CageMethod::MeanValue, {0.0f, 1.0f, 2.0f},
                                  {cage, bent, cage}, "cage", 1);
  TempDir dir;
  save_gltf(rig, dir.file("rig.glb"));
  const nlohmann::json v = validate(dir.file("rig.glb"));
  EXPECT_EQ(v["numErrors"], 0) << v.dump(1);
  EXPECT_EQ(v["numWarnings"], 0) << v.dump(1);
}

TEST(KhronosValidator, ReportsErrorsInACorruptFile) {
  // The validator is really consulted: a file with an out-of-range accessor gets errors.
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir dir;
  nlohmann::json j = test::read_json(test::gltf_asset("SimpleSkin.gltf"));
  j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
  test::write_json(dir.file("bad.gltf"), j);
  const nlohmann::json v = validate(dir.file("bad.gltf"));
  EXPECT_GT(v["numErrors"].get<int>(), 0);
}

// --- OBJ ---------------------------------------------------------------------------------------

struct ObjCounts {
  size_t v = 0, vn = 0, f = 0, o = 0;
  size_t max_index = 0;
};

ObjCounts count_obj(const std::string& text) {
  ObjCounts c;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0)
      ++c.v;
    else if (line.rfind("vn ", 0) == 0)
      ++c.vn;
    else if (line.rfind("o ", 0) == 0)
      ++c.o;
    else if (line.rfind("f ", 0) == 0) {
      ++c.f;
      std::istringstream f(line.substr(2));
      std::string tok;
      while (f >> tok) c.max_index = std::max(c.max_index, static_cast<size_t>(std::stoul(tok)));
    }
  }
  return c;
}

TEST(ObjOutput, CountsMatchTheScene) {
  const Scene s = load_gltf(test::gltf_asset("BoxAnimated.gltf"));
  PoseWorkspace ws;
  PosedScene p;
  pose_scene(s, &s.clips[0], 1.5f, {}, ws, p);
  TempDir dir;
  save_posed_obj(s, p, dir.file("box.obj"));
  EXPECT_EQ(dir.list(), std::vector<std::string>{"box.obj"});
  const ObjCounts c = count_obj(test::read_text(dir.file("box.obj")));
  EXPECT_EQ(c.v, 320u);
  EXPECT_EQ(c.vn, 320u);
  EXPECT_EQ(c.f, 254u);
  EXPECT_EQ(c.o, 2u);
  EXPECT_LE(c.max_index, 320u);
  EXPECT_GE(c.max_index, 225u);  // the second object's faces index past the first's vertices
}

TEST(ObjOutput, FailedWriteLeavesNothing) {
  const Scene s = load_gltf(test::gltf_asset("AnimatedTriangle.gltf"));
  TempDir dir;
  const std::string path = dir.file("missing/tri.obj");
  test::expect_input_error([&] { save_posed_obj(s, test::rest_pose(s), path); }, {path});
  EXPECT_TRUE(dir.list().empty());
}

// A scene of nodes only (no meshes, no motion: here an OpenSim model's body tree) writes a file
// with no buffer at all, which reads back (an empty buffer would be an empty GLB BIN chunk) and
// which the Khronos validator accepts.
TEST(GltfExport, NodesOnlySceneRoundTrips) {
  const Scene s = load_scene(test::shared_path("data/markers/opensim/gait2354_walk/subject01_simbody.osim"));
  ASSERT_EQ(s.nodes.size(), 12u);
  TempDir dir;
  for (const char* name : {"bodies.glb", "bodies.gltf"}) {
    save_gltf(s, dir.file(name));
    const Scene back = load_scene(dir.file(name));
    ASSERT_EQ(back.nodes.size(), s.nodes.size()) << name;
    for (size_t i = 0; i < s.nodes.size(); ++i) {
      EXPECT_EQ(back.nodes[i].name, s.nodes[i].name);
      EXPECT_LT((back.nodes[i].local.translation - s.nodes[i].local.translation).norm(), 1e-6f);
    }
  }
}

TEST(KhronosValidator, NodesOnlyGlbHasNoErrors) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir dir;
  save_gltf(load_scene(test::shared_path("data/markers/opensim/arm26/arm26.osim")), dir.file("arm.glb"));
  const nlohmann::json v = validate(dir.file("arm.glb"));
  EXPECT_EQ(v["numErrors"], 0) << v.dump(1);
}

TEST(LoadScene, DispatchesByExtension) {
  EXPECT_EQ(load_scene(test::gltf_asset("AnimatedTriangle.gltf")).format, "glTF 2.0 (.gltf)");
  EXPECT_EQ(load_scene(test::gltf_asset("Fox.glb")).format, "glTF 2.0 binary (.glb)");
  EXPECT_EQ(load_scene(test::shared_path("data/markers/opensim/arm26/arm26.osim")).format, "OpenSim model (.osim)");
  TempDir dir;
  test::write_text(dir.file("scene.xyz"), "hello");
  test::expect_input_error([&] { load_scene(dir.file("scene.xyz")); }, {dir.file("scene.xyz")});
}

}  // namespace
}  // namespace animkit
