// Retargeting between the shared skeletons: bone maps (presets, the guess by names and
// topology, JSON), bone directions carried over exactly, rest-pose differences taken out, the
// root's path scaled, and the CLI verb's outputs and errors.
#include <gtest/gtest.h>

#include <set>

#include "animkit/io/bvh.h"
#include "animkit/io/load.h"
#include "animkit/retarget/retarget.h"
#include "animkit/scene/edit.h"
#include "test_support.h"

namespace animkit::test {
namespace {

using retarget::BoneMap;

const char* kCmu = "data/bvh/cmu/01_01.bvh";
const char* kMixamo = "data/bvh/bvh-python/test_freebvh.bvh";
const char* kBandai = "data/bvh/bandai-namco/dataset-1_walk_normal_001.bvh";
const char* kMocapBank = "data/bvh/bvh-python/test_mocapbank.bvh";
const char* kBoxing = "data/bvh/assimp/Boxing_Toes.bvh";
const char* kAsf = "data/markers/cmu_01_01/01.asf";  // CMU's own skeleton; 01_01.amc beside it
const char* kAmc = "data/markers/cmu_01_01/01_01.amc";

Scene load(const std::string& rel) { return load_scene(shared_path(rel)); }

// World positions of every joint at time t (the reference sampler, FK by matrices).
std::vector<Eigen::Vector3f> joint_positions(const Scene& s, const Clip& clip, float t) {
  std::vector<Transform> locals(s.skeleton.rest);
  std::vector<std::vector<float>> weights(s.skeleton.size());
  SamplingCursor cursor;
  sample_clip_reference(clip, t, Extrapolation::Clamp, cursor, locals, weights);
  std::vector<Mat4> lm(locals.size()), wm(locals.size());
  local_matrices(locals, lm);
  local_to_model(s.skeleton.parents, lm, wm);
  std::vector<Eigen::Vector3f> p;
  for (const Mat4& m : wm) p.push_back(m.block<3, 1>(0, 3));
  return p;
}

double size_of(const std::vector<Eigen::Vector3f>& p) {
  Eigen::AlignedBox3f box;
  for (const auto& v : p) box.extend(v);
  return box.diagonal().norm();
}

TEST(BoneMaps, EachSharedSkeletonIsFoundByItsPreset) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {kCmu, "cmu"},         {kMixamo, "mixamo"},          {kBandai, "bandai-namco"},
      {kMocapBank, "biovision"}, {kBoxing, "biovision"},   {"data/gltf/CesiumMan.glb", "cesium"},
      {kAsf, "acclaim"},
      {"data/gltf/RiggedFigure.glb", "cesium"}};
  for (const auto& [file, preset] : cases) {
    const Scene s = load(file);
    const retarget::HumanoidJoints h = retarget::detect_humanoid(s.skeleton);
    EXPECT_EQ(h.preset, preset) << file;
    const retarget::BonePreset* p = retarget::find_bone_preset(preset);
    ASSERT_NE(p, nullptr);
    // Every bone the preset names is found, each on its own joint.
    const size_t expected = preset == "biovision" && file == kMocapBank ? p->bones.size() - 2 : p->bones.size();
    EXPECT_EQ(h.bones.size(), expected) << file;
    std::vector<int> joints;
    for (const auto& [bone, j] : h.bones) joints.push_back(j);
    std::sort(joints.begin(), joints.end());
    EXPECT_EQ(std::adjacent_find(joints.begin(), joints.end()), joints.end()) << file;
  }
}

TEST(BoneMaps, TheGuessByNamesAndTopologyAgreesWithThePresets) {
  // Limbs and the head as the presets name them; the torso's split into spine, chest and upper
  // chest is a convention, so only the hips are compared there.
  // Acclaim's names carry their side glued on ("lfemur", "rhumerus").
  for (const char* file : {kCmu, kMixamo, kBandai, kMocapBank, kBoxing, "data/gltf/CesiumMan.glb",
                           "data/gltf/RiggedFigure.glb", kAsf}) {
    const Scene s = load(file);
    const retarget::HumanoidJoints preset = retarget::detect_humanoid(s.skeleton);
    const retarget::HumanoidJoints guess = retarget::guess_humanoid(s.skeleton);
    int compared = 0;
    for (const auto& [bone, joint] : preset.bones) {
      if (bone == "spine" || bone == "chest" || bone == "upperChest" || bone == "neck") continue;
      EXPECT_EQ(guess.find(bone), joint) << file << ": " << bone << " guessed "
                                         << (guess.find(bone) >= 0 ? s.skeleton.names[guess.find(bone)] : "-")
                                         << ", preset " << s.skeleton.names[joint];
      ++compared;
    }
    EXPECT_GE(compared, 13) << file;
  }
}

TEST(BoneMaps, PresetsComposeThroughTheHumanoidBones) {
  const Scene cmu = load(kCmu), mixamo = load(kMixamo), cesium = load("data/gltf/CesiumMan.glb");
  const BoneMap m = retarget::make_bone_map("auto", cmu.skeleton, "cmu", mixamo.skeleton, "mixamo");
  EXPECT_EQ(m.source_preset, "cmu");
  EXPECT_EQ(m.target_preset, "mixamo");
  EXPECT_EQ(m.pairs.size(), 22u);
  EXPECT_EQ(mixamo.skeleton.names[m.target_of(cmu.skeleton.find("LeftForeArm"))], "mixamorig:LeftForeArm");
  EXPECT_TRUE(m.unmatched.empty());
  // CesiumMan has no clavicles and no upper chest: those are said to be left.
  const BoneMap c = retarget::make_bone_map("cmu:cesium", cmu.skeleton, "cmu", cesium.skeleton, "cesium");
  EXPECT_EQ(c.pairs.size(), 19u);
  EXPECT_EQ(c.unmatched.size(), 3u);
  EXPECT_TRUE(std::find(c.unmatched.begin(), c.unmatched.end(), "leftShoulder: no target joint") != c.unmatched.end());
}

TEST(BoneMaps, BadMapsAreErrorsNamingTheJointAndTheClosestNames) {
  const Scene cmu = load(kCmu), mixamo = load(kMixamo);
  const Skeleton& s = cmu.skeleton;
  const Skeleton& t = mixamo.skeleton;
  expect_input_error([&] { retarget::parse_bone_map(R"({"map": {"LeftArmm": "mixamorig:LeftArm"}})", "m.json", s, t); },
                     {"m.json", "map.LeftArmm", "LeftArm"});
  expect_input_error([&] { retarget::parse_bone_map(R"({"map": {"LeftArm": "LeftArm"}})", "m.json", s, t); },
                     {"m.json", "map.LeftArm", "mixamorig:LeftArm"});
  expect_input_error(
      [&] {
        retarget::parse_bone_map(R"({"map": {"LeftArm": "mixamorig:LeftArm", "RightArm": "mixamorig:LeftArm"}})",
                                 "m.json", s, t);
      },
      {"map.RightArm", "mapped twice"});
  expect_input_error([&] { retarget::parse_bone_map(R"({"map": {}})", "m.json", s, t); }, {"pairs no joints"});
  expect_input_error([&] { retarget::parse_bone_map(R"({"map": [1]})", "m.json", s, t); }, {"m.json", "map"});
  expect_input_error([&] { retarget::parse_bone_map("{\"map\": {", "m.json", s, t); }, {"m.json", "not valid JSON"});
  expect_input_error([&] { retarget::make_bone_map("nosuch", s, "a", t, "b"); }, {"--map", "mixamo"});
  // Nothing humanoid: a four-joint chain.
  const Scene chain = load("data/bvh/fairmotion/sinusoidal.bvh");
  expect_input_error([&] { retarget::make_bone_map("auto", s, "a", chain.skeleton, "chain.bvh"); },
                     {"chain.bvh", "no humanoid"});
}

// Bones whose both ends are mapped and whose start joint has a single mapped child on the
// target: their direction can be, and is, carried over exactly.
void expect_exact_chains(const retarget::DirectionQuality& q, const std::string& what) {
  std::map<std::string, int> children;
  for (const auto& b : q.bones) ++children[b.target];
  int exact = 0;
  for (const auto& b : q.bones)
    if (children[b.target] == 1) {
      EXPECT_LT(b.max_deg, 0.01) << what << ": " << b.target << " > " << b.child_target;
      ++exact;
    }
  EXPECT_GE(exact, 10) << what;
}

TEST(Retarget, BoneDirectionsCarryOverBetweenTheSharedSkeletons) {
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {kCmu, kMixamo}, {kCmu, kBandai}, {kBandai, kCmu}, {kCmu, "data/gltf/CesiumMan.glb"},
      {kBandai, "data/gltf/RiggedFigure.glb"}, {kMocapBank, kMixamo}, {kAmc, kMixamo}};
  for (const auto& [src, tgt] : pairs) {
    const Scene source = load(src), target = load(tgt);
    const BoneMap map = retarget::make_bone_map("auto", source.skeleton, src, target.skeleton, tgt);
    const retarget::RetargetResult r = retarget::retarget_clip(source, source.clips[0], target, map);
    const std::string what = src + " -> " + tgt;
    // One output frame per source frame, starting where the source starts.
    const std::vector<float>& times = source.clips[0].tracks[0].times;
    ASSERT_EQ(r.times.size(), times.size()) << what;
    EXPECT_EQ(r.times.front(), times.front()) << what;
    EXPECT_EQ(r.clip.start_time(), times.front()) << what;
    for (const Track& tr : r.clip.tracks) EXPECT_EQ(tr.key_count(), static_cast<int>(times.size())) << what;
    // Every rotation key is a unit quaternion.
    for (const Track& tr : r.clip.tracks)
      if (tr.path == TrackPath::Rotation)
        for (size_t k = 0; k < tr.times.size(); ++k)
          EXPECT_NEAR(Eigen::Map<const Eigen::Vector4f>(&tr.values[k * 4]).norm(), 1.0f, 1e-5f) << what;
    // Sample every 7th frame (all of a short take).
    std::vector<float> check;
    for (size_t f = 0; f < r.times.size(); f += r.times.size() > 300 ? 7 : 1) check.push_back(r.times[f]);
    const retarget::DirectionQuality q =
        retarget::bone_direction_quality(source, source.clips[0], target, r.clip, map, check);
    EXPECT_LT(q.median_deg, 2.0) << what;
    EXPECT_GE(q.bones.size(), 15u) << what;
    expect_exact_chains(q, what);
  }
}

TEST(Retarget, OntoItselfTheMotionIsReproduced) {
  // Every joint mapped to itself (a JSON map written out): every joint lands where it was.
  const Scene cmu = load(kCmu);
  nlohmann::json j;
  for (const std::string& n : cmu.skeleton.names) j["map"][n] = n;
  const BoneMap map = retarget::parse_bone_map(j.dump(), "self.json", cmu.skeleton, cmu.skeleton);
  ASSERT_EQ(map.pairs.size(), static_cast<size_t>(cmu.skeleton.size()));
  const retarget::RetargetResult r = retarget::retarget_clip(cmu, cmu.clips[0], cmu, map);
  EXPECT_NEAR(r.scale, 1.0, 1e-12);
  const double size = size_of(joint_positions(cmu, cmu.clips[0], 0));
  for (float t : {0.0f, 3.0f, 11.5f, 22.9f}) {
    const auto a = joint_positions(cmu, cmu.clips[0], t), b = joint_positions(cmu, r.clip, t);
    for (int k = 0; k < cmu.skeleton.size(); ++k)
      EXPECT_LT((a[k] - b[k]).norm(), 1e-5 * size) << cmu.skeleton.names[k] << " at " << t;
  }
}

TEST(Retarget, AnotherRestPoseGivesTheSamePosedBones) {
  // The Mixamo target with its arms lowered 40 degrees at rest (T-pose → A-pose) and its legs'
  // local frames turned (as a rig with bones along another axis would have them): the same
  // world positions come out frame by frame, since bone directions, not local axes, transfer.
  const Scene cmu = load(kCmu), mixamo = load(kMixamo);
  Scene a_pose = mixamo;
  const Skeleton& s = a_pose.skeleton;
  auto turn_rest = [&](const std::string& name, const Eigen::Quaternionf& q) {
    const int j = s.find(name);
    ASSERT_GE(j, 0) << name;
    a_pose.skeleton.rest[j].rotation = (a_pose.skeleton.rest[j].rotation * q).normalized();
  };
  turn_rest("mixamorig:LeftArm", Eigen::Quaternionf(Eigen::AngleAxisf(-0.7f, Eigen::Vector3f::UnitZ())));
  turn_rest("mixamorig:RightArm", Eigen::Quaternionf(Eigen::AngleAxisf(0.7f, Eigen::Vector3f::UnitZ())));
  turn_rest("mixamorig:LeftLeg", Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f(1, 2, 3).normalized())));
  const BoneMap m1 = retarget::make_bone_map("auto", cmu.skeleton, "a", mixamo.skeleton, "b");
  const BoneMap m2 = retarget::make_bone_map("auto", cmu.skeleton, "a", a_pose.skeleton, "b");
  const retarget::RetargetResult r1 = retarget::retarget_clip(cmu, cmu.clips[0], mixamo, m1);
  const retarget::RetargetResult r2 = retarget::retarget_clip(cmu, cmu.clips[0], a_pose, m2);
  const double size = size_of(joint_positions(mixamo, r1.clip, 0));
  for (float t : {0.0f, 4.0f, 9.0f, 17.0f}) {
    const auto p1 = joint_positions(mixamo, r1.clip, t), p2 = joint_positions(a_pose, r2.clip, t);
    for (const retarget::BonePair& p : m1.pairs)
      EXPECT_LT((p1[p.target] - p2[p.target]).norm(), 1e-5 * size) << s.names[p.target] << " at " << t;
  }
}

TEST(Retarget, TheRootPathIsScaledByLegLength) {
  const Scene cmu = load(kCmu);
  Scene big = cmu;
  scale_scene(big, 2.5f);
  const BoneMap map = retarget::make_bone_map("auto", cmu.skeleton, "a", big.skeleton, "b");
  const retarget::RetargetResult r = retarget::retarget_clip(cmu, cmu.clips[0], big, map);
  EXPECT_NEAR(r.scale, 2.5, 1e-5);
  ASSERT_EQ(r.roots, std::vector<int>{cmu.skeleton.find("Hips")});
  const int hips = cmu.skeleton.find("Hips");
  for (float t : {0.0f, 7.0f, 20.0f}) {
    const auto a = joint_positions(cmu, cmu.clips[0], t), b = joint_positions(big, r.clip, t);
    EXPECT_LT((2.5f * a[hips] - b[hips]).norm(), 1e-4 * a[hips].norm()) << t;
  }
  // An explicit scale replaces the estimate.
  retarget::RetargetOptions o;
  o.scale = 1;
  EXPECT_EQ(retarget::retarget_clip(cmu, cmu.clips[0], big, map, o).scale, 1);
}

TEST(Retarget, UnmappedTargetJointsKeepTheirRestPose) {
  const Scene cmu = load(kCmu), mixamo = load(kMixamo);
  const BoneMap map = retarget::make_bone_map("auto", cmu.skeleton, "a", mixamo.skeleton, "b");
  const retarget::RetargetResult r = retarget::retarget_clip(cmu, cmu.clips[0], mixamo, map);
  std::vector<bool> driven(mixamo.skeleton.size(), false);
  for (const Track& tr : r.clip.tracks) driven[tr.target] = true;
  for (int k = 0; k < mixamo.skeleton.size(); ++k)
    EXPECT_EQ(driven[k], map.source_of(k) >= 0) << mixamo.skeleton.names[k];
}

TEST(Retarget, ASourceClipWithMorphWeightsRetargets) {
  // Morph-weight tracks are sampled beside the joints' (into their own buffers) and ignored.
  Scene cmu = load(kCmu);
  Track w;
  w.target = 0;
  w.path = TrackPath::Weights;
  w.width = 2;
  w.times = {0.0f, 1.0f};
  w.values = {0, 1, 1, 0};
  cmu.clips[0].tracks.push_back(w);
  const Scene mixamo = load(kMixamo);
  const BoneMap map = retarget::make_bone_map("auto", cmu.skeleton, "a", mixamo.skeleton, "b");
  retarget::RetargetOptions o;
  o.ik_feet = true;
  const retarget::RetargetResult r = retarget::retarget_clip(cmu, cmu.clips[0], mixamo, map, o);
  EXPECT_EQ(r.times.size(), 2752u);
  const retarget::DirectionQuality q = retarget::bone_direction_quality(cmu, cmu.clips[0], mixamo, r.clip, map, {0.5f});
  EXPECT_LT(q.median_deg, 2.0);
}

TEST(Retarget, FootContactsOfARealWalkAlternate) {
  // The Bandai-Namco walk: some foot is on the floor in nearly every frame, and each foot in
  // between a third and four fifths of them.
  const Scene walk = load(kBandai);
  const BoneMap map = retarget::make_bone_map("auto", walk.skeleton, "a", walk.skeleton, "b");
  const std::vector<float>& times = walk.clips[0].tracks[0].times;
  const std::vector<retarget::FootContacts> feet = retarget::detect_foot_contacts(walk, walk.clips[0], map, times);
  ASSERT_EQ(feet.size(), 2u);
  size_t supported = 0;
  for (size_t f = 0; f < times.size(); ++f) supported += feet[0].contact[f] || feet[1].contact[f];
  EXPECT_GE(supported, 0.9 * times.size());
  for (const auto& foot : feet) {
    const size_t n = std::count(foot.contact.begin(), foot.contact.end(), 1);
    EXPECT_GT(n, times.size() / 3) << foot.bone;
    EXPECT_LT(n, times.size() * 4 / 5) << foot.bone;
  }
}

TEST(Retarget, PinnedFeetSlideNoMoreThanTheSources) {
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {kCmu, kMixamo}, {kCmu, "data/gltf/CesiumMan.glb"}, {kBandai, kCmu}, {kCmu, kBandai},
      {kMocapBank, kMixamo}};  // a source with far fewer joints than its target
  for (const auto& [src, tgt] : pairs) {
    const Scene source = load(src), target = load(tgt);
    const BoneMap map = retarget::make_bone_map("auto", source.skeleton, src, target.skeleton, tgt);
    retarget::RetargetOptions o;
    const retarget::RetargetResult plain = retarget::retarget_clip(source, source.clips[0], target, map, o);
    o.ik_feet = true;
    const retarget::RetargetResult pinned = retarget::retarget_clip(source, source.clips[0], target, map, o);
    const std::string what = src + " -> " + tgt;
    ASSERT_EQ(pinned.contacts.size(), 2u) << what;
    EXPECT_GT(pinned.ik_frames, 0) << what;
    const auto slide = retarget::foot_sliding(source, source.clips[0], target, pinned.clip, map, pinned.times,
                                              pinned.contacts);
    for (const auto& f : slide) {
      EXPECT_GT(f.frames, 20) << what << " " << f.bone;
      EXPECT_LE(f.target, f.source) << what << " " << f.bone;
    }
    // The legs change, the rest of the body does not.
    const auto a = joint_positions(target, plain.clip, plain.times[plain.times.size() / 2]);
    const auto b = joint_positions(target, pinned.clip, plain.times[plain.times.size() / 2]);
    for (const char* bone : {"head", "leftHand", "rightHand", "hips"}) {
      const int k = retarget::detect_humanoid(target.skeleton).find(bone);
      ASSERT_GE(k, 0) << bone;
      EXPECT_LT((a[k] - b[k]).norm(), 1e-5 * size_of(a)) << what << " " << bone;
    }
  }
}

TEST(RetargetReference, BoneDirectionsBeatThreeJsRetargetClipOnTheSamePairs) {
  // tools/reference/retarget_compare.mjs runs three.js SkeletonUtils.retargetClip with the
  // same map (options.names), hips and root scale, and measures both results with one measure
  // of its own, posing animkit's BVH through three.js's BVHLoader.
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir d;
  // The issue's pairs (a BVH onto a glTF character among them) and MocapBank onto Mixamo.
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {shared_path(kCmu), shared_path(kMixamo)},
      {shared_path(kCmu), shared_path(kBandai)},
      {shared_path(kBandai), shared_path(kCmu)},
      {shared_path(kMocapBank), shared_path(kMixamo)},
      {shared_path(kCmu), gltf_asset("CesiumMan.glb")}};
  for (const auto& [src, tgt] : pairs) {
    const std::string what = src + " -> " + tgt;
    const std::string out = d.file(tgt.ends_with(".glb") ? "out.glb" : "out.bvh"), map = d.file("map.json");
    const CommandResult r = run_cli("retarget " + shell_quote(src) + " --onto " + shell_quote(tgt) + " --out " +
                                    shell_quote(out) + " --json");
    ASSERT_EQ(r.exit_code, 0) << what << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    nlohmann::json m;
    m["pairs"] = nlohmann::json::array();
    for (const auto& p : j["map"]["pairs"]) {
      m["pairs"].push_back({{"source", p["source_joint"]}, {"target", p["target_joint"]}});
      if (p["bone"] == "hips") m["hip"] = p["source_joint"];
    }
    write_json(map, m);
    char scale[64];
    std::snprintf(scale, sizeof scale, "%.17g", j["scale"].get<double>());
    const CommandResult c = run_command("node " + shell_quote(source_path("tools/reference/retarget_compare.mjs")) +
                                        " " + shell_quote(src) + " " + shell_quote(tgt) +
                                        " " + shell_quote(out) + " " + shell_quote(map) + " --scale " + scale);
    ASSERT_EQ(c.exit_code, 0) << what << ": " << c.err;
    const nlohmann::json q = nlohmann::json::parse(c.out);
    EXPECT_GE(q["bones"].get<int>(), 15) << what;
    const double ours = q["animkit"]["median_deg"], theirs = q["three"]["median_deg"];
    EXPECT_LT(ours, 2.0) << what;
    EXPECT_LT(ours, theirs) << what;
    EXPECT_LE(q["animkit"]["p95_deg"].get<double>(), q["three"]["p95_deg"].get<double>()) << what;
    EXPECT_EQ(q["frame_shift"]["animkit"], 0) << what;
  }
}

TEST(RetargetCli, WritesTheTargetWithTheNewClipAndReportsTheMap) {
  TempDir d;
  const std::string out = d.file("cesium.glb");
  const CommandResult r = run_cli("retarget " + shell_quote(shared_path(kCmu)) + " --onto " +
                                  shell_quote(gltf_asset("CesiumMan.glb")) + " --out " + shell_quote(out) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["map"]["source_preset"], "cmu");
  EXPECT_EQ(j["map"]["target_preset"], "cesium");
  EXPECT_EQ(j["frames"], 2752);
  EXPECT_LT(j["bone_directions"]["median_deg"].get<double>(), 2.0);
  // The character keeps its own clip, mesh, skin and material beside the new clip.
  const Scene orig = load_scene(gltf_asset("CesiumMan.glb"));
  const Scene s = load_scene(out);
  ASSERT_EQ(s.clips.size(), orig.clips.size() + 1);
  EXPECT_EQ(s.clips.back().name, "01_01");
  EXPECT_EQ(s.clips.back().tracks[0].key_count(), 2752);
  EXPECT_EQ(s.meshes.size(), orig.meshes.size());
  EXPECT_EQ(s.skins.size(), orig.skins.size());
  EXPECT_EQ(s.materials.size(), orig.materials.size());
  EXPECT_EQ(s.images.size(), orig.images.size());
  // BVH onto BVH keeps the target's channel layout.
  const std::string bvh = d.file("bandai.bvh");
  ASSERT_EQ(run_cli("retarget " + shell_quote(shared_path(kCmu)) + " --onto " + shell_quote(shared_path(kBandai)) +
                    " --out " + shell_quote(bvh))
                .exit_code,
            0);
  const BvhData b = load_bvh(bvh), layout = load_bvh(shared_path(kBandai));
  EXPECT_EQ(b.frame_count(), 2752);
  ASSERT_EQ(b.joints.size(), layout.joints.size());
  for (size_t k = 0; k < b.joints.size(); ++k) {
    EXPECT_EQ(b.joints[k].name, layout.joints[k].name);
    EXPECT_EQ(b.joints[k].channels, layout.joints[k].channels);
  }
}

TEST(RetargetCli, AVrmIsAGlbInAndOutAndStaysValid) {
  // A .vrm is a GLB: read and written as one. The output passes the Khronos validator with no
  // error and no warning the character did not already have.
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir d;
  const std::string vrm = d.file("cesium.vrm"), out = d.file("out.vrm");
  write_bytes(vrm, read_bytes(gltf_asset("CesiumMan.glb")));
  ASSERT_EQ(run_cli("retarget " + shell_quote(shared_path(kBandai)) + " --onto " + shell_quote(vrm) +
                    " --ik feet --out " + shell_quote(out))
                .exit_code,
            0);
  EXPECT_EQ(load_scene(out).clips.size(), 2u);
  auto codes = [](const std::string& file) {
    const nlohmann::json v = nlohmann::json::parse(command_stdout(
        "node " + shell_quote(source_path("tools/reference/validate.mjs")) + " " + shell_quote(file) + " 2>/dev/null"));
    EXPECT_EQ(v["numErrors"], 0) << file << ": " << v.dump();
    std::set<std::string> c;
    for (const auto& m : v["messages"]) c.insert(m["code"].get<std::string>());
    return c;
  };
  const std::set<std::string> before = codes(vrm), after = codes(out);
  for (const std::string& c : after) EXPECT_TRUE(before.count(c)) << "new validator message " << c;
}

TEST(RetargetCli, AVrmsOwnHumanoidIsItsPreset) {
  // CesiumMan with its nodes renamed so that no preset knows them, and a VRMC_vrm humanoid
  // saying which node plays which bone (the cesium preset's choice): `--map auto` takes the
  // file's humanoid, and the motion carries over as well as through the preset.
  TempDir d;
  const std::string plain = d.file("cesium.gltf"), vrm = d.file("cesium_vrm.gltf"), out = d.file("out.glb");
  ASSERT_EQ(run_cli("convert " + shell_quote(gltf_asset("CesiumMan.glb")) + " " + shell_quote(plain)).exit_code, 0);
  const Scene scene = load_scene(plain);
  const retarget::HumanoidJoints h = retarget::apply_preset(*retarget::find_bone_preset("cesium"), scene.skeleton);
  nlohmann::json j = nlohmann::json::parse(read_text(plain));
  for (size_t i = 0; i < j["nodes"].size(); ++i) j["nodes"][i]["name"] = "n" + std::to_string(i);
  nlohmann::json bones = nlohmann::json::object();
  for (const auto& [bone, joint] : h.bones) bones[bone] = {{"node", scene.node_of_joint[joint]}};
  j["extensions"]["VRMC_vrm"] = {{"specVersion", "1.0"}, {"humanoid", {{"humanBones", bones}}}};
  j["extensionsUsed"].push_back("VRMC_vrm");
  write_json(vrm, j);
  EXPECT_EQ(load_scene(vrm).humanoid.size(), h.bones.size());
  const CommandResult r =
      run_cli("retarget " + shell_quote(shared_path(kCmu)) + " --onto " + shell_quote(vrm) + " --out " + shell_quote(out) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json q = nlohmann::json::parse(r.out);
  EXPECT_EQ(q["map"]["target_preset"], "vrm");
  EXPECT_EQ(q["map"]["pairs"].size(), h.bones.size());
  EXPECT_LT(q["bone_directions"]["median_deg"].get<double>(), 2.0);
  // The file's humanoid is kept (the extension is written back as it was).
  EXPECT_EQ(load_scene(out).humanoid.size(), h.bones.size());
  // "vrm" names it; a side without one is an error.
  EXPECT_EQ(run_cli("retarget " + shell_quote(shared_path(kCmu)) + " --onto " + shell_quote(vrm) + " --map cmu:vrm --out " +
                    shell_quote(out))
                .exit_code,
            0);
  const CommandResult bad = run_cli("retarget " + shell_quote(shared_path(kCmu)) + " --onto " + shell_quote(vrm) +
                                    " --map vrm --out " + shell_quote(d.file("no.glb")));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_TRUE(contains(bad.err, "VRM humanoid")) << bad.err;
  EXPECT_FALSE(fs::exists(d.file("no.glb")));
  // A humanoid naming a node that does not exist: exit 1 with the JSON path.
  j["extensions"]["VRMC_vrm"]["humanoid"]["humanBones"]["hips"]["node"] = 999;
  write_json(vrm, j);
  const CommandResult broken = run_cli("info " + shell_quote(vrm));
  EXPECT_EQ(broken.exit_code, 1);
  EXPECT_TRUE(contains(broken.err, "extensions.VRMC_vrm.humanoid.humanBones.hips.node")) << broken.err;
}

TEST(RetargetCli, BadInputIsExitOneAndWritesNothing) {
  TempDir d;
  const std::string out = d.file("out.glb");
  auto run = [&](const std::string& args) { return run_cli("retarget " + args + " --out " + shell_quote(out)); };
  const std::string cmu = shell_quote(shared_path(kCmu));
  const std::string map = d.file("map.json");
  write_text(map, R"({"map": {"Hips": "mixamorig:Hips", "LeftFooot": "mixamorig:LeftFoot"}})");
  struct Case {
    std::string args;
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {cmu + " --onto " + shell_quote(shared_path(kMixamo)) + " --map " + shell_quote(map),
       {"map.json", "LeftFooot", "LeftFoot"}},
      {cmu + " --onto " + shell_quote(shared_path("data/bvh/fairmotion/sinusoidal.bvh")),
       {"sinusoidal.bvh", "no humanoid"}},
      {cmu + " --onto " + shell_quote(shared_path(kMixamo)) + " --map nosuch", {"--map", "presets"}},
      {cmu + " --onto " + shell_quote(gltf_asset("BoxAnimated.gltf")), {"BoxAnimated.gltf", "no skin"}},
      {cmu + " --onto " + shell_quote(shared_path(kMixamo)) + " --clip 7", {"clip"}},
      {shell_quote(gltf_asset("RiggedFigure.glb")) + " --onto " + shell_quote(shared_path(kMixamo)) + " --clip 9",
       {"clip"}},
  };
  for (const Case& c : cases) {
    const CommandResult r = run(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.err;
    for (const std::string& f : c.fragments) EXPECT_TRUE(contains(r.err, f)) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // A source without motion: an Acclaim skeleton alone is a skeleton at rest.
  const CommandResult r =
      run(shell_quote(shared_path("data/markers/cmu_01_01/01.asf")) + " --onto " + shell_quote(shared_path(kMixamo)));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "no clip")) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace animkit::test
