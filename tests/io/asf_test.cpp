// Acclaim ASF/AMC: both CMU subjects read, the rest pose is the bones laid end to end, small
// skeletons written here move as the Acclaim definition says, and CMU 01_01.amc agrees with
// the independent cgspeed BVH conversion of the same take frame by frame; the CLI end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "../test_support.h"
#include "animkit/core/error.h"
#include "animkit/io/asf.h"
#include "animkit/io/bvh.h"
#include "animkit/io/load.h"
#include "animkit/scene/pose.h"

using namespace animkit;

namespace {

std::string cmu(const std::string& rel) { return test::shared_path("data/markers/" + rel); }

// World positions of every node of `s` at `t` (no clip: the rest pose). A workspace kept over
// calls keeps its sampling cursor: playing a clip frame by frame stays linear.
std::vector<Eigen::Vector3d> world_positions(const Scene& s, const Clip* clip, float t, PoseWorkspace& ws) {
  PosedScene posed;
  PoseOptions o;
  o.meshes = false;
  pose_scene(s, clip, t, o, ws, posed);
  std::vector<Eigen::Vector3d> out;
  for (const Mat4& m : posed.node_world) out.push_back(m.block<3, 1>(0, 3).cast<double>());
  return out;
}
std::vector<Eigen::Vector3d> world_positions(const Scene& s, const Clip* clip, float t) {
  PoseWorkspace ws;
  return world_positions(s, clip, t, ws);
}

int node(const Scene& s, const std::string& name) {
  for (size_t i = 0; i < s.nodes.size(); ++i)
    if (s.nodes[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no node " << name;
  return 0;
}

Scene scene_of(const std::string& asf_text, const std::string& amc_text = "") {
  const AsfData asf = parse_asf(asf_text.data(), asf_text.size(), "t.asf");
  if (amc_text.empty()) return asf_to_scene(asf, nullptr);
  const AmcData amc = parse_amc(amc_text.data(), amc_text.size(), asf, "t.amc");
  return asf_to_scene(asf, &amc);
}

}  // namespace

TEST(Asf, ReadsBothCmuSubjects) {
  const AsfData a = load_asf(cmu("cmu_01_01/01.asf"));
  EXPECT_EQ(a.version, "1.10");
  EXPECT_EQ(a.name, "VICON");
  EXPECT_EQ(a.length, 0.45);
  EXPECT_NEAR(a.metres_per_unit(), 0.0564444, 1e-7);
  EXPECT_TRUE(a.degrees);
  ASSERT_EQ(a.bones.size(), 30u);
  EXPECT_EQ(a.dof_count(), 62);  // the MANIFEST's count
  EXPECT_EQ(a.root.order,
            (std::vector<AsfDof>{AsfDof::Tx, AsfDof::Ty, AsfDof::Tz, AsfDof::Rx, AsfDof::Ry, AsfDof::Rz}));
  const AsfBone& femur = a.bones[a.find("lfemur")];
  EXPECT_EQ(femur.id, 2);
  EXPECT_NEAR(femur.length, 7.1578, 1e-12);
  EXPECT_NEAR(femur.direction.norm(), 1.0, 1e-12);
  EXPECT_NEAR(femur.direction.x(), 0.34202, 1e-5);
  EXPECT_EQ(femur.axis, Eigen::Vector3d(0, 0, 20));
  EXPECT_EQ(femur.dof, (std::vector<AsfDof>{AsfDof::Rx, AsfDof::Ry, AsfDof::Rz}));
  ASSERT_EQ(femur.limits.size(), 3u);  // over three lines
  EXPECT_EQ(femur.limits[0], std::make_pair(-160.0, 20.0));
  EXPECT_EQ(femur.limits[2], std::make_pair(-60.0, 70.0));
  EXPECT_EQ(a.bones[a.find("lhipjoint")].dof.size(), 0u);
  EXPECT_EQ(a.bones[femur.parent].name, "lhipjoint");
  const AsfBone& foot = a.bones[a.find("lfoot")];
  EXPECT_EQ(foot.dof, (std::vector<AsfDof>{AsfDof::Rx, AsfDof::Rz}));
  EXPECT_EQ(foot.axis_order, (std::array<int, 3>{0, 1, 2}));
  std::vector<std::string> roots, thorax;
  for (int c : a.root_children) roots.push_back(a.bones[c].name);
  for (int c : a.bones[a.find("thorax")].children) thorax.push_back(a.bones[c].name);
  EXPECT_EQ(roots, (std::vector<std::string>{"lhipjoint", "rhipjoint", "lowerback"}));
  EXPECT_EQ(thorax, (std::vector<std::string>{"lowerneck", "lclavicle", "rclavicle"}));

  const AmcData m = load_amc(cmu("cmu_01_01/01_01.amc"), a);
  EXPECT_EQ(m.frame_count(), 2751);
  EXPECT_EQ(m.first_frame, 1);
  EXPECT_TRUE(m.fully_specified);
  EXPECT_TRUE(m.degrees);
  EXPECT_EQ(m.channel_count, 62);
  EXPECT_EQ(m.values[0], 9.37216);  // frame 1: root 9.37216 17.8693 -17.3198 -2.01677 -7.59696 -3.23164
  EXPECT_EQ(m.values[5], -3.23164);
  EXPECT_EQ(m.values[m.bone_column[a.find("lradius")]], 136.231);
  EXPECT_EQ(m.lines[0], 5);  // two comments and two keywords first

  const AsfData b = load_asf(cmu("cmu_11_01/11.asf"));
  ASSERT_EQ(b.bones.size(), 30u);
  EXPECT_EQ(b.dof_count(), 62);
  EXPECT_NEAR(b.bones[b.find("lfemur")].length, 7.33161, 1e-12);  // another subject's lengths
  EXPECT_EQ(load_amc(cmu("cmu_11_01/11_01.amc"), b).frame_count(), 597);
}

TEST(Asf, RestPoseLaysTheBonesEndToEnd) {
  const AsfData a = load_asf(cmu("cmu_01_01/01.asf"));
  const Scene s = asf_to_scene(a, nullptr);
  EXPECT_EQ(s.format, "Acclaim ASF");
  EXPECT_TRUE(s.clips.empty());
  // root + 30 bones + an end node for each of the 7 bones without children (as BVH's End Sites)
  ASSERT_EQ(s.nodes.size(), 38u);
  EXPECT_EQ(s.nodes[0].name, "root");
  EXPECT_EQ(s.nodes[1].name, "lhipjoint");  // depth first, in :hierarchy order
  EXPECT_EQ(s.nodes[6].name, "ltoes_end");
  for (size_t i = 1; i < s.nodes.size(); ++i) EXPECT_LT(s.nodes[i].parent, static_cast<int>(i));
  const std::vector<Eigen::Vector3d> p = world_positions(s, nullptr, 0);
  EXPECT_LT(p[0].norm(), 1e-12);  // position 0 0 0
  // Independently of the scene: every bone's end is its start + direction · length in world
  // axes, its start its parent's end.
  std::vector<Eigen::Vector3d> start(a.bones.size());
  std::vector<int> todo(a.root_children.begin(), a.root_children.end());
  while (!todo.empty()) {
    const int b = todo.back();
    todo.pop_back();
    const AsfBone& bone = a.bones[b];
    start[b] = bone.parent < 0 ? a.root.position
                               : start[bone.parent] + a.bones[bone.parent].direction * a.bones[bone.parent].length;
    EXPECT_LT((p[node(s, bone.name)] - start[b]).norm(), 1e-5) << bone.name;
    const Eigen::Vector3d end = start[b] + bone.direction * bone.length;
    for (int c : bone.children) EXPECT_LT((p[node(s, a.bones[c].name)] - end).norm(), 1e-5) << a.bones[c].name;
    if (bone.children.empty()) EXPECT_LT((p[node(s, bone.name + "_end")] - end).norm(), 1e-5) << bone.name;
    todo.insert(todo.end(), bone.children.begin(), bone.children.end());
  }
  // The head's top about 1.7 m above the feet (the skeleton is in the file's unit, 1/0.45 in).
  const double height = (p[node(s, "head_end")].y() - p[node(s, "ltoes_end")].y()) * a.metres_per_unit();
  EXPECT_GT(height, 1.5);
  EXPECT_LT(height, 1.9);
  // Node frames are world axes at rest.
  for (const Node& n : s.nodes) EXPECT_TRUE(n.local.rotation.isApprox(Quat::Identity())) << n.name;
}

// Two bones along +X: "upper" (length 2) with its local frame axis 90 0 90 XYZ, so that
// C = Rz(90°)·Rx(90°) maps its local x onto world y; "lower" (length 1) with world axes.
const char* kChain = R"(# a comment
:version 1.10
:name chain
:units
  mass 1.0
  length 1.0
  angle deg
:documentation
  free text: (ignored), # even this
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    id 1
    name upper
    direction 1 0 0
    length 2
    axis 90 0 90 XYZ
    dof rx
    limits (-inf inf)
  end
  begin
    id 2
    name lower
    direction 2 0 0
    length 1
    axis 0 0 0 XYZ
    dof rz
    limits (-10.0 170.0)
  end
:hierarchy
  begin
    root upper
    upper lower
  end
)";

TEST(Asf, TwoBoneChainMovesAsTheDefinitionSays) {
  // Frame 1: the root moved by (1, 2, 3); upper 90° about its local x = world y: it then points
  // along -Z, and ends at (1, 2, 1). Lower 90° about z after it: Ry(90°)·Rz(90°) maps +X onto
  // +Y, so it ends at (1, 3, 1). Frame 2: all zero, the rest pose moved by (1, 2, 3).
  const std::string amc =
      ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 0 0 0\nupper 90\nlower 90\n2\nroot 1 2 3 0 0 0\n"
      "upper 0\nlower 0\n";
  const Scene s = scene_of(kChain, amc);
  EXPECT_EQ(s.format, "Acclaim ASF/AMC");
  ASSERT_EQ(s.nodes.size(), 4u);  // root, upper, lower, lower_end
  ASSERT_EQ(s.clips.size(), 1u);
  const Clip& c = s.clips[0];
  EXPECT_EQ(c.name, "t");
  EXPECT_DOUBLE_EQ(c.sample_period, 1.0 / 120);
  for (const Track& t : c.tracks) {
    EXPECT_EQ(t.interpolation, Interpolation::Linear);
    ASSERT_EQ(t.times.size(), 2u);
    EXPECT_FLOAT_EQ(t.times[1], 1.0f / 120);
  }
  std::vector<Eigen::Vector3d> p = world_positions(s, &c, 0);
  const int lower = node(s, "lower"), end = node(s, "lower_end");
  EXPECT_LT((p[0] - Eigen::Vector3d(1, 2, 3)).norm(), 1e-6);
  EXPECT_LT((p[lower] - Eigen::Vector3d(1, 2, 1)).norm(), 1e-6) << p[lower].transpose();
  EXPECT_LT((p[end] - Eigen::Vector3d(1, 3, 1)).norm(), 1e-6) << p[end].transpose();
  p = world_positions(s, &c, 1.0f / 120);
  EXPECT_LT((p[lower] - Eigen::Vector3d(3, 2, 3)).norm(), 1e-6);
  EXPECT_LT((p[end] - Eigen::Vector3d(4, 2, 3)).norm(), 1e-6);  // the direction 2 0 0 is normalised
  // :RADIANS reads the same motion in radians; an AMC without a unit takes the ASF's.
  const std::string rad = ":RADIANS\n1\nroot 1 2 3 0 0 0\nupper " + std::to_string(std::numbers::pi / 2) + "\nlower " +
                          std::to_string(std::numbers::pi / 2) + "\n";
  const Scene sr = scene_of(kChain, rad);
  p = world_positions(sr, &sr.clips[0], 0);
  EXPECT_LT((p[end] - Eigen::Vector3d(1, 3, 1)).norm(), 1e-5);
  // The limits are kept (the first unbounded).
  const AsfData a = parse_asf(kChain, std::strlen(kChain), "t.asf");
  EXPECT_EQ(a.bones[0].limits[0].first, -INFINITY);
  EXPECT_EQ(a.bones[0].limits[0].second, INFINITY);
  EXPECT_EQ(a.bones[1].limits[0], std::make_pair(-10.0, 170.0));
}

TEST(Asf, RotationsApplyInTheOrderListed) {
  // dof rx ry, 90° each: Rx first, then Ry, R = Ry·Rx, which takes +Y to +Z and then to +X.
  // (The other order, Rx·Ry, would leave it at +Z.) The root's order RZ RY RX likewise turns
  // about z first.
  const std::string asf =
      ":version 1.10\n:root\n order RZ RY RX TX TY TZ\n axis XYZ\n position 0 1 0\n"
      " orientation 0 0 0\n:bonedata\n begin\n name b\n direction 0 1 0\n length 1\n"
      " axis 0 0 0 XYZ\n dof rx ry\n end\n:hierarchy\n begin\n root b\n end\n";
  Scene s = scene_of(asf, "1\nroot 0 0 0 0 0 0\nb 90 90\n");
  std::vector<Eigen::Vector3d> p = world_positions(s, &s.clips[0], 0);
  EXPECT_LT((p[node(s, "b_end")] - Eigen::Vector3d(1, 1, 0)).norm(), 1e-6) << p[2].transpose();
  // The root: RZ 90° first, then RX 90°: +Y → -X → -X (the other way round: +Y → +Z → +Z).
  s = scene_of(asf, "1\nroot 90 0 90 5 0 0\nb 0 0\n");
  p = world_positions(s, &s.clips[0], 0);
  EXPECT_LT((p[0] - Eigen::Vector3d(5, 1, 0)).norm(), 1e-6);  // position 0 1 0 + TX 5
  EXPECT_LT((p[node(s, "b_end")] - Eigen::Vector3d(4, 1, 0)).norm(), 1e-6) << p[2].transpose();
}

TEST(Asf, TranslationAndLengthDof) {
  // "tx" moves the bone's start along its local x (here world z, axis 0 -90 0); "l" lengthens it.
  const std::string asf =
      ":root\n order TX TY TZ\n:bonedata\n begin\n name a\n direction 1 0 0\n length 1\n"
      " axis 0 -90 0 XYZ\n dof tx l\n end\n begin\n name b\n direction 0 1 0\n length 1\n end\n"
      ":hierarchy\n begin\n root a\n a b\n end\n";
  const Scene s = scene_of(asf, "1\nroot 0 0 0\na 2 0.5\n");
  const std::vector<Eigen::Vector3d> p = world_positions(s, &s.clips[0], 0);
  EXPECT_LT((p[node(s, "a")] - Eigen::Vector3d(0, 0, 2)).norm(), 1e-6) << p[1].transpose();
  EXPECT_LT((p[node(s, "b")] - Eigen::Vector3d(1.5, 0, 2)).norm(), 1e-6) << p[2].transpose();
  EXPECT_LT((p[node(s, "b_end")] - Eigen::Vector3d(1.5, 1, 2)).norm(), 1e-6);
}

TEST(Asf, HeldValuesWithoutFullySpecified) {
  // A frame that leaves a bone out keeps its previous values; :FULLY-SPECIFIED forbids it.
  const std::string amc = "1\nroot 0 0 0 0 0 0\nupper 90\nlower 0\n2\nroot 0 0 0 0 0 0\n";
  const AsfData a = parse_asf(kChain, std::strlen(kChain), "t.asf");
  const AmcData m = parse_amc(amc.data(), amc.size(), a, "t.amc");
  ASSERT_EQ(m.frame_count(), 2);
  EXPECT_EQ(m.values[m.channel_count + m.bone_column[0]], 90);
  const std::string full = ":FULLY-SPECIFIED\n" + amc;
  test::expect_input_error([&] { parse_amc(full.data(), full.size(), a, "t.amc"); },
                           {"t.amc", "line 6", "frame 2 has no line for bone \"upper\"", "FULLY-SPECIFIED"});
}

// CMU 01_01.amc against the cgspeed BVH conversion of the same take
// (../shared/data/bvh/cmu/01_01.bvh; BVH frame k = AMC frame k, BVH frame 0 is the converter's
// rest frame). The map, measured from the rest skeletons: lengths are equal (the BVH's
// LeftUpLeg→LeftLeg offset is 7.1578, lfemur's length; scale 1, both in CMU units of 1/0.45 in
// = 0.0564444 m) and the axes are the same (both Y-up, no axis change). The converter keeps
// every ASF bone as a joint (named differently, mapped below) but places the children of the
// three bones with several children (thorax, lwrist, rwrist) at that bone's start, i.e. it
// drops those bones' lengths: its joints above the thorax lie 2.065 units (11.7 cm) from the
// ASF's. The markers of 01_01.c3d side with the ASF: the shoulder markers sit 7 cm from the
// ASF's shoulder joints, 19 cm from the BVH's. So each BVH joint is compared with the ASF joint
// less the world vectors of those dropped ancestors; after that correction the positions agree
// to 9.5e-5 units (5 µm; the BVH writes its root translation to 4 decimals).
TEST(AsfReference, CmuAmcAgreesWithTheBvhConversionEveryFrame) {
  const Scene amc = load_scene(cmu("cmu_01_01/01_01.amc"));
  const BvhData bvh_data = load_bvh(test::shared_path("data/bvh/cmu/01_01.bvh"));
  const Scene bvh = bvh_to_scene(bvh_data, "bvh");
  const std::map<std::string, std::string> asf_of = {{"Hips", "root"},
                                                     {"LHipJoint", "lhipjoint"},
                                                     {"LeftUpLeg", "lfemur"},
                                                     {"LeftLeg", "ltibia"},
                                                     {"LeftFoot", "lfoot"},
                                                     {"LeftToeBase", "ltoes"},
                                                     {"LeftToeBase_end", "ltoes_end"},
                                                     {"RHipJoint", "rhipjoint"},
                                                     {"RightUpLeg", "rfemur"},
                                                     {"RightLeg", "rtibia"},
                                                     {"RightFoot", "rfoot"},
                                                     {"RightToeBase", "rtoes"},
                                                     {"RightToeBase_end", "rtoes_end"},
                                                     {"LowerBack", "lowerback"},
                                                     {"Spine", "upperback"},
                                                     {"Spine1", "thorax"},
                                                     {"Neck", "lowerneck"},
                                                     {"Neck1", "upperneck"},
                                                     {"Head", "head"},
                                                     {"Head_end", "head_end"},
                                                     {"LeftShoulder", "lclavicle"},
                                                     {"LeftArm", "lhumerus"},
                                                     {"LeftForeArm", "lradius"},
                                                     {"LeftHand", "lwrist"},
                                                     {"LeftFingerBase", "lhand"},
                                                     {"LFingers", "lfingers"},
                                                     {"LFingers_end", "lfingers_end"},
                                                     {"LThumb", "lthumb"},
                                                     {"LThumb_end", "lthumb_end"},
                                                     {"RightShoulder", "rclavicle"},
                                                     {"RightArm", "rhumerus"},
                                                     {"RightForeArm", "rradius"},
                                                     {"RightHand", "rwrist"},
                                                     {"RightFingerBase", "rhand"},
                                                     {"RFingers", "rfingers"},
                                                     {"RFingers_end", "rfingers_end"},
                                                     {"RThumb", "rthumb"},
                                                     {"RThumb_end", "rthumb_end"}};
  ASSERT_EQ(asf_of.size(), bvh.nodes.size());  // every BVH joint and End Site
  ASSERT_EQ(amc.nodes.size(), bvh.nodes.size());
  // The unit map from the rest skeletons: femur length / the BVH's offset to the knee.
  const AsfData asf = load_asf(cmu("cmu_01_01/01.asf"));
  const double scale =
      bvh.nodes[node(bvh, "LeftLeg")].local.translation.cast<double>().norm() / asf.bones[asf.find("lfemur")].length;
  EXPECT_NEAR(scale, 1.0, 1e-5);

  const int dropped[] = {node(amc, "thorax"), node(amc, "lwrist"), node(amc, "rwrist")};
  std::vector<int> amc_node;  // of each BVH node
  for (const Node& n : bvh.nodes) amc_node.push_back(node(amc, asf_of.at(n.name)));
  std::vector<int> first_child(amc.nodes.size(), -1);
  for (size_t i = amc.nodes.size(); i-- > 1;) first_child[amc.nodes[i].parent] = static_cast<int>(i);
  const Clip& ca = amc.clips[0];
  const Clip& cb = bvh.clips[0];
  ASSERT_EQ(ca.tracks[0].times.size(), 2751u);
  ASSERT_EQ(cb.tracks[0].times.size(), 2752u);
  double worst = 0, worst_uncorrected = 0;
  std::string worst_joint;
  int worst_frame = -1;
  PoseWorkspace wa, wb;
  for (int k = 1; k <= 2751; ++k) {
    const std::vector<Eigen::Vector3d> pa = world_positions(amc, &ca, ca.tracks[0].times[k - 1], wa);
    const std::vector<Eigen::Vector3d> pb = world_positions(bvh, &cb, cb.tracks[0].times[k], wb);
    for (size_t j = 0; j < bvh.nodes.size(); ++j) {
      const int n = amc_node[j];
      Eigen::Vector3d expected = pa[n];
      for (int a = amc.nodes[n].parent; a >= 0; a = amc.nodes[a].parent)
        for (int d : dropped)
          if (a == d) expected -= pa[first_child[d]] - pa[d];  // the bone's world vector
      const double e = (pb[j] * scale - expected).norm();
      worst_uncorrected = std::max(worst_uncorrected, (pb[j] * scale - pa[n]).norm());
      if (e > worst) {
        worst = e;
        worst_joint = bvh.nodes[j].name;
        worst_frame = k;
      }
    }
  }
  // Measured: 9.5e-5 units (5.4 µm) at worst; the wrong rotation order would be off by ~30 units.
  EXPECT_LT(worst, 1.5e-4) << "worst at AMC frame " << worst_frame << ", BVH joint " << worst_joint;
  EXPECT_LT(worst * asf.metres_per_unit(), 1e-5);  // metres
  EXPECT_GT(worst_uncorrected, 2.0);               // the dropped lengths are real
  std::printf("ASF/AMC vs BVH, every frame: worst %.3g units (%.3g mm) at frame %d, %s\n", worst,
              worst * asf.metres_per_unit() * 1000, worst_frame, worst_joint.c_str());
}

TEST(AsfCli, InfoAndConvertEndToEnd) {
  const std::string amc = cmu("cmu_01_01/01_01.amc");
  test::CommandResult r = test::run_cli("info " + test::shell_quote(amc));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(test::contains(r.out, "Acclaim AMC")) << r.out;
  EXPECT_TRUE(test::contains(r.out, "2751")) << r.out;
  EXPECT_TRUE(test::contains(r.out, "0.0564444 m")) << r.out;
  r = test::run_cli("info " + test::shell_quote(amc) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 2751);
  EXPECT_EQ(j["bone_count"], 30);
  EXPECT_EQ(j["dof_count"], 62);
  EXPECT_EQ(j["bones"][1]["name"], "lfemur");
  EXPECT_EQ(j["bones"][1]["limits"][0][0], -160.0);

  test::TempDir d;
  const Scene ref = load_scene(amc);
  // → BVH: every frame at 120 fps; posed like the AMC to the BVH's 6 decimals.
  r = test::run_cli("convert " + test::shell_quote(amc) + " " + test::shell_quote(d.file("x.bvh")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const BvhData b = load_bvh(d.file("x.bvh"));
  EXPECT_EQ(b.frame_count(), 2751);
  EXPECT_NEAR(1 / b.frame_time, 120, 1e-9);
  const Scene sb = bvh_to_scene(b, "x");
  ASSERT_EQ(sb.nodes.size(), ref.nodes.size());
  // → glTF: the same motion, node for node (and a stick figure so that viewers show it).
  r = test::run_cli("convert " + test::shell_quote(amc) + " " + test::shell_quote(d.file("x.glb")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Scene sg = load_scene(d.file("x.glb"));
  ASSERT_EQ(sg.clips.size(), 1u);
  EXPECT_EQ(sg.clips[0].name, "01_01");
  for (int f : {0, 700, 2750}) {
    const float t = ref.clips[0].tracks[0].times[f];
    const std::vector<Eigen::Vector3d> pr = world_positions(ref, &ref.clips[0], t);
    const std::vector<Eigen::Vector3d> pb = world_positions(sb, &sb.clips[0], sb.clips[0].tracks[0].times[f]);
    const std::vector<Eigen::Vector3d> pg = world_positions(sg, &sg.clips[0], t);
    for (size_t n = 0; n < ref.nodes.size(); ++n) {
      EXPECT_EQ(sb.nodes[n].name, ref.nodes[n].name);
      EXPECT_LT((pb[n] - pr[n]).norm(), 1e-4) << f << " " << ref.nodes[n].name;
      EXPECT_LT((pg[node(sg, ref.nodes[n].name)] - pr[n]).norm(), 1e-4) << f << " " << ref.nodes[n].name;
    }
  }
  // An AMC whose skeleton is not beside it: the error names the path tried and --asf; --asf
  // names it.
  const std::string lone = d.file("walk_03.amc");
  std::filesystem::create_symlink(amc, lone);
  r = test::run_cli("info " + test::shell_quote(lone));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(test::contains(r.err, d.file("walk.asf"))) << r.err;
  EXPECT_TRUE(test::contains(r.err, "--asf")) << r.err;
  r = test::run_cli("pose " + test::shell_quote(lone) + " --asf " + test::shell_quote(cmu("cmu_01_01/01.asf")) +
                    " --frame 10 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(test::contains(r.out, "\"lfemur\"")) << r.out.substr(0, 300);
  // --amc-fps sets the rate: 2751 frames at 60 fps last 45.83 s.
  r = test::run_cli("info " + test::shell_quote(amc) + " --amc-fps 60 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["duration"].get<double>(), 2750 / 60.0, 1e-9);
}
