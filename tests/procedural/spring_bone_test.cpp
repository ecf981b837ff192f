// Spring bones (VRMC_springBone 1.0): against @pixiv/three-vrm-springbone frame by frame, the
// properties that hold without a reference, and the reader's errors.
#include <gtest/gtest.h>

#include <cmath>

#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/procedural/simulate.h"
#include "animkit/scene/pose.h"
#include "test_support.h"

namespace animkit::test {
namespace {

using procedural::SpringBoneModel;

std::string fox() { return gltf_asset("Fox.glb"); }

// A point given in the Fox's world at rest, in node `node`'s space (for collider offsets).
Vec3 in_node_space(const Scene& s, int node, const Vec3& world_point) {
  const PosedScene rest = rest_pose(s);
  return (rest.node_world[node].inverse() * world_point.homogeneous()).head<3>();
}
Vec3 rest_position(const Scene& s, int node) { return rest_pose(s).node_world[node].col(3).head<3>(); }
std::string xyz(const Vec3& v) {
  char b[128];
  std::snprintf(b, sizeof b, "%.9g,%.9g,%.9g", v.x(), v.y(), v.z());
  return b;
}
int node_index(const Scene& s, const std::string& name) {
  for (size_t i = 0; i < s.nodes.size(); ++i)
    if (s.nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

struct Simulated {
  Scene scene;  // the baked output
  int clip = -1;
  std::vector<float> times;
};

// A simulated file: its clip and the key times of the spring bones' tracks.
Simulated baked_result(const std::string& file, int clip) {
  Simulated s;
  s.scene = load_scene(file);
  s.clip = clip;
  const SpringBoneModel model(s.scene);
  for (const Track& tr : s.scene.clips[s.clip].tracks)
    if (!model.bones.empty() && tr.path == TrackPath::Rotation && tr.target == model.bones.front().joint)
      s.times = tr.times;
  return s;
}

int validator_errors(const std::string& file) {
  const nlohmann::json v = nlohmann::json::parse(
      command_stdout("node " + shell_quote(source_path("tools/reference/validate.mjs")) + " " + shell_quote(file)));
  return v["numErrors"].get<int>();
}

// `springs add` with `add_args` on the Fox, then `simulate` by `clip` for 5 s at 60 Hz.
Simulated simulate_fox(TempDir& d, const std::string& add_args, const std::string& clip, std::string* sprung_out,
                       const std::string& simulate_args = "") {
  const std::string sprung = d.file("sprung.glb"), baked = d.file("baked.glb");
  CommandResult r = run_cli("springs add " + shell_quote(fox()) + " " + add_args + " --out " + shell_quote(sprung));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_cli("simulate " + shell_quote(sprung) + " --clip " + clip + " --fps 60 --duration 5 " + simulate_args +
              " --out " + shell_quote(baked));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  *sprung_out = sprung;
  const Scene out = load_scene(baked);
  return baked_result(baked, out.find_clip(clip));
}

// Every spring node's world matrix at every frame against three-vrm's (the worst difference:
// positions over the Fox's size, rotation entries as they are).
struct Agreement {
  double position = 0, rotation = 0;
  size_t frames = 0;
};
Agreement against_three_vrm(const Simulated& sim, const std::string& sprung, int clip_index, TempDir& d) {
  nlohmann::json spec = {{"clip", clip_index}, {"fps", 60}, {"frames", sim.times.size()}};
  write_json(d.file("spec.json"), spec);
  int code = 0;
  const nlohmann::json ref =
      nlohmann::json::parse(command_stdout("node " + shell_quote(source_path("tools/reference/springbone_sim.mjs")) +
                                               " " + shell_quote(sprung) + " " + shell_quote(d.file("spec.json")),
                                           &code));
  EXPECT_EQ(code, 0);
  const double size = bbox_diagonal(rest_pose(sim.scene));
  Agreement a;
  PoseWorkspace ws;
  PosedScene posed;
  PoseOptions po;
  po.meshes = false;
  for (size_t f = 0; f < sim.times.size() && f < ref["frames"].size(); ++f) {
    pose_scene(sim.scene, &sim.scene.clips[sim.clip], sim.times[f], po, ws, posed);
    const auto& nodes = ref["nodes"];
    for (size_t k = 0; k < nodes.size(); ++k) {
      const Mat4& m = posed.node_world[nodes[k].get<int>()];
      const auto& r = ref["frames"][f][k];
      for (int c = 0; c < 16; ++c) {
        const double diff = std::abs(m(c % 4, c / 4) - r[c].get<double>());
        if (c >= 12)
          a.position = std::max(a.position, diff / size);
        else if (c % 4 < 3)
          a.rotation = std::max(a.rotation, diff);
      }
    }
    ++a.frames;
  }
  return a;
}

// The largest distance, over the frames, between the tail's tip as simulated and as the clip
// alone puts it, over the tail's length.
double tip_departure(const Scene& base, const Simulated& sim, const std::string& clip) {
  const int tip = node_index(base, "b_Tail03_014"), root = node_index(base, "b_Tail01_012");
  const double length = (rest_position(base, tip) - rest_position(base, root)).norm();
  PoseWorkspace wa, wb;
  PosedScene a, b;
  PoseOptions po;
  po.meshes = false;
  po.extrapolation = Extrapolation::Loop;
  double worst = 0;
  for (float t : sim.times) {
    pose_scene(sim.scene, &sim.scene.clips[sim.clip], t, po, wa, a);
    pose_scene(base, &base.clips[base.find_clip(clip)], t, po, wb, b);
    worst = std::max<double>(worst, (a.node_world[tip].col(3) - b.node_world[tip].col(3)).norm() / length);
  }
  return worst;
}

TEST(SpringBoneReference, TheFoxsTailAgreesWithThreeVrmUnderWalkAndRun) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  const Scene base = load_scene(fox());
  for (const std::string clip : {"Walk", "Run"}) {
    TempDir d;
    std::string sprung;
    const Simulated sim =
        simulate_fox(d, "--chain b_Tail01_012 b_Tail02_013 b_Tail03_014 --stiffness 1.2 --drag 0.4 --gravity-power 0.3",
                     clip, &sprung);
    ASSERT_EQ(sim.times.size(), 301u);
    const Agreement a = against_three_vrm(sim, sprung, base.find_clip(clip), d);
    EXPECT_EQ(a.frames, 301u);
    EXPECT_LT(a.position, 1e-4) << clip;
    EXPECT_LT(a.rotation, 1e-4) << clip;
    // The tail does swing: its tip leaves where the clip alone puts it by a good part of the
    // tail's length.
    EXPECT_GT(tip_departure(base, sim, clip), 0.2) << clip;
  }
}

// How deep the tail's joints go into a sphere on `node` (offset, radius incl. the hit radius),
// at worst over the frames (≤ 0: never inside).
double deepest_in_sphere(const Scene& base, const Simulated& sim, int node, const Vec3& offset, double radius) {
  PoseWorkspace ws;
  PosedScene posed;
  PoseOptions po;
  po.meshes = false;
  double deepest = -INFINITY;
  for (float t : sim.times) {
    pose_scene(sim.scene, &sim.scene.clips[sim.clip], t, po, ws, posed);
    const Vec3 c = (posed.node_world[node] * offset.homogeneous()).head<3>();
    for (const char* j : {"b_Tail02_013", "b_Tail03_014"})
      deepest = std::max<double>(deepest, radius - (posed.node_world[node_index(base, j)].col(3).head<3>() - c).norm());
  }
  return deepest;
}

TEST(SpringBoneReference, CollidersACenterAndSidewaysGravityAgreeWithThreeVrm) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  const Scene base = load_scene(fox());
  const int hip = node_index(base, "b_Hip_01"), thigh = node_index(base, "b_LeftLeg01_015");
  const Vec3 t2 = rest_position(base, node_index(base, "b_Tail02_013"));
  const Vec3 t3 = rest_position(base, node_index(base, "b_Tail03_014"));
  // A sphere just below the tail's middle (which gravity pulls the tail into), a capsule along
  // the left thigh.
  const Vec3 sphere_offset = in_node_space(base, hip, 0.5f * (t2 + t3) - Vec3(0, 9, 0));
  const std::string sphere = "b_Hip_01:6:" + xyz(sphere_offset);
  const std::string capsule = "b_LeftLeg01_015:5:0,0,0:" +
                              xyz(in_node_space(base, thigh, rest_position(base, node_index(base, "b_LeftLeg02_016"))));
  for (const std::string center : {"", " --center b_Hip_01"}) {
    TempDir d;
    std::string sprung;
    const Simulated sim = simulate_fox(d,
                                       "--chain b_Tail01_012 b_Tail02_013 b_Tail03_014 --stiffness 0.5 --drag 0.2 "
                                       "--gravity-power 40 --gravity-dir 0.6,-0.8,0 --hit-radius 2 --sphere " +
                                           sphere + " --capsule " + capsule + center,
                                       "Run", &sprung);
    const Agreement a = against_three_vrm(sim, sprung, base.find_clip("Run"), d);
    EXPECT_EQ(a.frames, 301u);
    EXPECT_LT(a.position, 1e-4) << center;
    EXPECT_LT(a.rotation, 1e-4) << center;
    // The tail does reach the sphere; as the specification has it (one push, then the bone's
    // length restored), it may stay a little inside, here under 5% of the collision radius.
    const double inside = deepest_in_sphere(base, sim, hip, sphere_offset, 6 + 2);
    EXPECT_GT(inside, 0.0) << center;
    EXPECT_LT(inside, 0.05 * 8) << center;
    // With more collision rounds it stays out (to float rounding), and moves otherwise alike.
    TempDir d2;
    std::string sprung2;
    const Simulated rounds = simulate_fox(d2,
                                          "--chain b_Tail01_012 b_Tail02_013 b_Tail03_014 --stiffness 0.5 --drag 0.2 "
                                          "--gravity-power 40 --gravity-dir 0.6,-0.8,0 --hit-radius 2 --sphere " +
                                              sphere + " --capsule " + capsule + center,
                                          "Run", &sprung2, "--collision-passes 16");
    EXPECT_LT(deepest_in_sphere(base, rounds, hip, sphere_offset, 6 + 2), 1e-4 * 8) << center;
  }
}

TEST(SpringBoneReference, TheDemoCharactersTailAgreesWithThreeVrm) {
  // The procedural character as `demo` writes it (its tail a spring with capsules on the
  // thighs), simulated again by `simulate` and by three-vrm over its walk.
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir d;
  ASSERT_EQ(run_cli("demo --out " + shell_quote(d.path().string())).exit_code, 0);
  const std::string character = d.file("character.glb"), baked = d.file("baked.glb");
  ASSERT_EQ(
      run_cli("simulate " + shell_quote(character) + " --fps 60 --duration 5 --out " + shell_quote(baked)).exit_code,
      0);
  const Simulated sim = baked_result(baked, 0);
  ASSERT_EQ(SpringBoneModel(sim.scene).bones.size(), 3u);
  ASSERT_EQ(sim.times.size(), 301u);
  const Agreement a = against_three_vrm(sim, character, 0, d);
  EXPECT_EQ(a.frames, 301u);
  EXPECT_LT(a.position, 1e-4);
  EXPECT_LT(a.rotation, 1e-4);
}

TEST(SpringBoneReference, CesiumMansArmsAsASpringRigAgreeWithThreeVrm) {
  // `springs add` on another character: both of CesiumMan's arms made springs (the walk's arm
  // swing replaced by simulated dangling), a sphere on the torso; the file is valid glTF.
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir d;
  const std::string one = d.file("one.glb"), both = d.file("both.glb"), baked = d.file("baked.glb");
  const std::string cesium = gltf_asset("CesiumMan.glb");
  ASSERT_EQ(run_cli("springs add " + shell_quote(cesium) +
                    " --chain Skeleton_arm_joint_L__4_ Skeleton_arm_joint_L__3_ Skeleton_arm_joint_L__2_"
                    " --gravity-power 2 --stiffness 0.5 --hit-radius 0.05 --sphere torso_joint_3:0.12 --out " +
                    shell_quote(one))
                .exit_code,
            0);
  ASSERT_EQ(run_cli("springs add " + shell_quote(one) +
                    " --chain Skeleton_arm_joint_R Skeleton_arm_joint_R__2_ Skeleton_arm_joint_R__3_"
                    " --gravity-power 2 --stiffness 0.5 --out " +
                    shell_quote(both))
                .exit_code,
            0);
  ASSERT_EQ(run_cli("simulate " + shell_quote(both) + " --fps 60 --duration 3 --out " + shell_quote(baked)).exit_code,
            0);
  EXPECT_EQ(validator_errors(baked), 0);
  const Simulated sim = baked_result(baked, 0);
  ASSERT_EQ(SpringBoneModel(sim.scene).bones.size(), 4u);
  ASSERT_EQ(sim.times.size(), 181u);
  const Agreement a = against_three_vrm(sim, both, 0, d);
  EXPECT_EQ(a.frames, 181u);
  EXPECT_LT(a.position, 1e-4);
  EXPECT_LT(a.rotation, 1e-4);
}

TEST(SpringBoneReference, NodeConstraintsOfEveryKindAgreeWithThreeVrm) {
  // Aim, roll and rotation constraints (evaluated after the clip, before the springs) and a tail
  // spring in one file, written by animkit; three-vrm's node-constraint and spring-bone managers
  // on the same file.
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  const Scene base = load_scene(fox());
  TempDir d;
  const std::string constrained = d.file("constrained.glb");
  const CommandResult r = run_cli("constrain " + shell_quote(fox()) +
                                  " --aim b_Neck_04,b_LeftHand_011,+Y,0.8 --roll b_RightForeArm_07,b_LeftForeArm_010,X"
                                  " --rotation b_RightUpperArm_06,b_LeftUpperArm_09,0.5 --out " +
                                  shell_quote(constrained));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(load_scene(constrained).constraints.size(), 3u);
  EXPECT_EQ(validator_errors(constrained), 0);
  const nlohmann::json info = nlohmann::json::parse(run_cli("info " + shell_quote(constrained) + " --json").out);
  ASSERT_EQ(info["constraints"].size(), 3u);
  EXPECT_EQ(
      info["constraints"][0],
      nlohmann::json(
          {{"node", "b_Neck_04"}, {"kind", "aim"}, {"source", "b_LeftHand_011"}, {"weight", 0.8f}, {"axis", "+Y"}}));
  TempDir d2;
  // springs add on the constrained file (simulate_fox starts from the Fox: do it by hand).
  const std::string both = d2.file("both.glb"), baked = d2.file("baked.glb");
  ASSERT_EQ(run_cli("springs add " + shell_quote(constrained) +
                    " --chain b_Tail01_012 b_Tail02_013 b_Tail03_014 --gravity-power 10 --out " + shell_quote(both))
                .exit_code,
            0);
  ASSERT_EQ(run_cli("simulate " + shell_quote(both) + " --clip Walk --fps 60 --duration 5 --out " + shell_quote(baked))
                .exit_code,
            0);
  const Simulated sim = baked_result(baked, base.find_clip("Walk"));
  ASSERT_EQ(sim.times.size(), 301u);
  const Agreement a = against_three_vrm(sim, both, base.find_clip("Walk"), d2);
  EXPECT_EQ(a.frames, 301u);
  EXPECT_LT(a.position, 1e-4);
  EXPECT_LT(a.rotation, 1e-4);
  // The constraints do turn their nodes away from what the clip alone gives.
  PoseWorkspace wa, wb;
  PosedScene pa, pb;
  PoseOptions po;
  po.meshes = false;
  double turned = 0;
  const int neck = node_index(base, "b_Neck_04");
  for (float t : sim.times) {
    pose_scene(sim.scene, &sim.scene.clips[sim.clip], t, po, wa, pa);
    po.extrapolation = Extrapolation::Loop;
    pose_scene(base, &base.clips[base.find_clip("Walk")], t, po, wb, pb);
    po.extrapolation = Extrapolation::Clamp;
    turned = std::max<double>(
        turned,
        (pa.node_world[neck].topLeftCorner<3, 3>() - pb.node_world[neck].topLeftCorner<3, 3>()).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(turned, 0.1);
}

}  // namespace
}  // namespace animkit::test
