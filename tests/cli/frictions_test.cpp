// What a new user runs into first: the rest and bind poses, ik on a real character (helper nodes
// stay, unmet targets fail, unknown names get suggestions, the file's materials and clips
// survive), and what info says about a scene.
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "../test_support.h"
#include "animkit/io/load.h"
#include "animkit/scene/pose.h"

namespace animkit {
namespace {

using json = nlohmann::json;
using test::contains;
using test::run_cli;
using test::shell_quote;
using test::TempDir;

const std::string kCesium = test::gltf_asset("CesiumMan.glb");

json cli_json(const std::string& args) {
  const test::CommandResult r = run_cli(args);
  EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json::object();
}

TEST(PoseRestAndBind, RestIsTheNodesOwnTransformsAndBindGivesTheStoredVertices) {
  const Scene s = load_scene(kCesium);
  PoseWorkspace ws;
  PosedScene rest;
  pose_scene(s, nullptr, 0.0f, {}, ws, rest);
  const json r = cli_json("pose " + shell_quote(kCesium) + " --rest --json");
  EXPECT_EQ(r["pose"], "rest");
  ASSERT_EQ(r["nodes"].size(), s.nodes.size());
  for (size_t n = 0; n < s.nodes.size(); ++n)
    for (int k = 0; k < 16; ++k) EXPECT_FLOAT_EQ(r["nodes"][n]["world"][k].get<float>(), rest.node_world[n].data()[k]);

  // CesiumMan's rest pose is not its bind pose (its joints rest elsewhere): --bind undoes the
  // skinning, so the vertices come out as the file stores them.
  const json b = cli_json("pose " + shell_quote(kCesium) + " --bind --json");
  EXPECT_EQ(b["pose"], "bind");
  const Points& stored = s.meshes[0].primitives[0].positions;
  const std::vector<double> got = b["meshes"][0]["primitives"][0]["positions"];
  ASSERT_EQ(got.size(), static_cast<size_t>(stored.size()));
  double worst = 0;
  for (Eigen::Index v = 0; v < stored.rows(); ++v)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(got[3 * v + c] - stored(v, c)));
  EXPECT_LT(worst, 1e-5);
  const std::vector<double> at_rest = r["meshes"][0]["primitives"][0]["positions"];
  double moved = 0;
  for (size_t i = 0; i < got.size(); ++i) moved = std::max(moved, std::abs(at_rest[i] - got[i]));
  EXPECT_GT(moved, 1e-3);  // so the test tells the two apart

  EXPECT_EQ(run_cli("pose " + shell_quote(kCesium) + " --rest --time 1").exit_code, 2);
  EXPECT_EQ(run_cli("pose " + shell_quote(kCesium) + " --rest --bind").exit_code, 2);
  EXPECT_EQ(run_cli("pose " + shell_quote(kCesium)).exit_code, 2);
}

TEST(IkOnACharacter, HelperNodesStayAndTheFileKeepsItsMaterialsAndClip) {
  TempDir dir;
  const std::string out = dir.file("posed.glb");
  const json j = cli_json("ik " + shell_quote(kCesium) + " --target Skeleton_arm_joint_L__3_=0.45,1.0,0.2 --json --out " +
                          shell_quote(out));
  EXPECT_EQ(j["status"], "converged");
  const Scene in = load_scene(kCesium), posed = load_scene(out);
  ASSERT_EQ(posed.nodes.size(), in.nodes.size());
  std::vector<char> skin_joint(in.nodes.size(), 0);
  for (int n : in.skins[0].joints) skin_joint[n] = 1;
  int moved = 0;
  for (size_t n = 0; n < in.nodes.size(); ++n) {
    const bool same = posed.nodes[n].local.translation == in.nodes[n].local.translation &&
                      posed.nodes[n].local.rotation.coeffs() == in.nodes[n].local.rotation.coeffs();
    if (!skin_joint[n]) EXPECT_TRUE(same && posed.nodes[n].matrix.has_value() == in.nodes[n].matrix.has_value())
        << in.nodes[n].name << " is no joint of the skin and must not move";
    moved += !same;
  }
  EXPECT_GE(moved, 2);  // the arm
  // The hips hold, so the feet stay where they were; --move-root lets them go.
  auto feet = [](const Scene& sc) {
    PoseWorkspace ws;
    PosedScene p;
    pose_scene(sc, nullptr, 0.0f, {}, ws, p);
    std::vector<Vec3> out;
    for (size_t n = 0; n < sc.nodes.size(); ++n)
      if (sc.nodes[n].name.rfind("leg_joint_", 0) == 0) out.push_back(p.node_world[n].block<3, 1>(0, 3));
    return out;
  };
  const std::vector<Vec3> before = feet(in), after = feet(posed);
  ASSERT_EQ(before.size(), 8u);
  for (size_t k = 0; k < before.size(); ++k) EXPECT_LT((before[k] - after[k]).norm(), 1e-5) << k;
  const std::string loose = dir.file("loose.glb");
  ASSERT_EQ(run_cli("ik " + shell_quote(kCesium) + " --target Skeleton_arm_joint_L__3_=0.45,1.0,0.2 --move-root --out " +
                    shell_quote(loose))
                .exit_code,
            0);
  const std::vector<Vec3> swung = feet(load_scene(loose));
  double most = 0;
  for (size_t k = 0; k < before.size(); ++k) most = std::max<double>(most, (before[k] - swung[k]).norm());
  EXPECT_GT(most, 0.01) << "with the hips free the solver swings the legs";
  // Its walk and the pose clip; its material, texture and UVs.
  ASSERT_EQ(posed.clips.size(), 2u);
  EXPECT_EQ(posed.clips[1].name, "ik");
  const std::vector<unsigned char> bytes = test::read_bytes(out);
  uint32_t jl;
  std::memcpy(&jl, bytes.data() + 12, 4);
  const json g = json::parse(bytes.begin() + 20, bytes.begin() + 20 + jl);
  EXPECT_EQ(g["materials"].size(), 1u);
  EXPECT_EQ(g["images"].size(), 1u);
  EXPECT_TRUE(g["meshes"][0]["primitives"][0]["attributes"].contains("TEXCOORD_0"));
}

json validate(const std::string& file) {
  int code = -1;
  const std::string out = test::command_stdout(
      "node " + shell_quote(test::source_path("tools/reference/validate.mjs")) + " " + shell_quote(file) + " 2>/dev/null",
      &code);
  return code == 2 ? json::object() : json::parse(out);
}

std::set<std::string> warning_codes(const json& report) {
  std::set<std::string> s;
  for (const json& m : report["messages"])
    if (m["severity"] == 1) s.insert(m["code"].get<std::string>());
  return s;
}

TEST(IkOnACharacter, TheOutputPassesTheValidatorWithNoNewWarnings) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir dir;
  const std::string out = dir.file("posed.glb");
  ASSERT_EQ(run_cli("ik " + shell_quote(kCesium) + " --target Skeleton_arm_joint_L__3_=0.45,1.0,0.2 --out " +
                    shell_quote(out))
                .exit_code,
            0);
  const json before = validate(kCesium), after = validate(out);
  ASSERT_TRUE(after.contains("numErrors")) << "the validator ran";
  EXPECT_EQ(after["numErrors"], 0) << after.dump(1);
  const std::set<std::string> was = warning_codes(before);
  for (const std::string& c : warning_codes(after)) EXPECT_TRUE(was.count(c)) << "new warning " << c;
}

TEST(IkOnACharacter, ATargetNotMetIsAnErrorUnlessBestEffort) {
  TempDir dir;
  const std::string bvh = shell_quote(test::shared_path("data/bvh/cmu/01_01.bvh"));
  const test::CommandResult r = run_cli("ik " + bvh + " --target LeftHand=1000,0,0 --out " + shell_quote(dir.file("x.bvh")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "not met") && contains(r.err, "residual LeftHand")) << r.err;
  EXPECT_TRUE(dir.list().empty());
  const json j = cli_json("ik " + bvh + " --target LeftHand=1000,0,0 --best-effort --json");
  EXPECT_EQ(j["status"], "unreachable");
  EXPECT_GT(j["effectors"][0]["position_error"].get<double>(), 900);
}

TEST(IkOnACharacter, AnUnknownJointListsTheClosestNames) {
  const test::CommandResult r =
      run_cli("ik " + shell_quote(test::shared_path("data/bvh/cmu/01_01.bvh")) + " --target Hand=1,2,3");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "no joint named \"Hand\"") && contains(r.err, "\"LeftHand\"") &&
              contains(r.err, "\"RightHand\""))
      << r.err;
}

TEST(InfoText, ListsTheNodeTreeAndTheScenesSize) {
  const test::CommandResult r = run_cli("info " + shell_quote(kCesium));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "\n  Z_UP\n    Armature\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "      Skeleton_torso_joint_1 *\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "size: 1.138 x 1.507 x 0.312")) << r.out;  // CesiumMan is 1.5 m tall
  const json j = cli_json("info " + shell_quote(kCesium) + " --json");
  EXPECT_NEAR(j["bounds"]["size"][1].get<double>(), 1.507, 1e-3);
}

}  // namespace
}  // namespace animkit
