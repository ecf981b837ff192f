// animkit blend, pose --layer and render --layer: layers parsed, baked, posed; errors.
#include <gtest/gtest.h>

#include "animkit/blend/additive.h"
#include "animkit/blend/layers.h"
#include "animkit/io/bvh.h"
#include "animkit/io/load.h"
#include "test_support.h"

namespace animkit::test {
namespace {

TEST(Layers, ParsedWithWeightsMasksAndAdditiveFlags) {
  const Scene fox = load_scene(gltf_asset("Fox.glb"));
  blend::Layer l = blend::parse_layer("Walk", fox);
  EXPECT_EQ(l.clip, fox.find_clip("Walk"));
  EXPECT_EQ(l.weight, 1);
  EXPECT_TRUE(l.mask.empty());
  EXPECT_FALSE(l.additive);
  l = blend::parse_layer("2:0.25:mask=b_Neck_04,b_Tail01_012:additive", fox);
  EXPECT_EQ(l.clip, 2);
  EXPECT_FLOAT_EQ(l.weight, 0.25f);
  EXPECT_TRUE(l.additive);
  ASSERT_EQ(l.mask.size(), static_cast<size_t>(fox.skeleton.size()));
  // The named joints and everything below them.
  for (int j = 0; j < fox.skeleton.size(); ++j) {
    bool below = false;
    for (int a = j; a >= 0; a = fox.skeleton.parents[a])
      below = below || fox.skeleton.names[a] == "b_Neck_04" || fox.skeleton.names[a] == "b_Tail01_012";
    EXPECT_EQ(l.mask[j], below ? 1.0f : 0.0f) << fox.skeleton.names[j];
  }
  // Mixamo joint names hold ':'.
  const Scene mixamo = load_scene(shared_path("data/bvh/bvh-python/test_freebvh.bvh"));
  l = blend::parse_layer("0:0.5:mask=mixamorig:Spine", mixamo);
  EXPECT_EQ(l.mask[mixamo.skeleton.find("mixamorig:Head")], 1.0f);
  EXPECT_EQ(l.mask[mixamo.skeleton.find("mixamorig:LeftUpLeg")], 0.0f);
  expect_input_error([&] { blend::parse_layer("Wlak", fox); }, {"Wlak", "Walk"});
  expect_input_error([&] { blend::parse_layer("Walk:mask=b_Nekc_04", fox); }, {"b_Nekc_04", "b_Neck_04"});
  expect_input_error([&] { blend::parse_layer("Walk:-1", fox); }, {"weight"});
  expect_input_error([&] { blend::parse_layer("Walk:mask=", fox); }, {"mask"});
  expect_input_error([&] { blend::LayerBlend(fox, {blend::parse_layer("Walk:additive", fox)}); }, {"additive"});
}

// With nlerp, LayerBlend samples into SoA poses and blends them with SoaBlendingJob: the same
// pose, to float rounding, as sampling Transforms and running BlendingJob by hand — a crossfade,
// a masked layer and an additive one on the Fox, over its clips' whole range.
TEST(Layers, NlerpOnSoaPosesGivesTheTransformJobsPose) {
  const Scene fox = load_scene(gltf_asset("Fox.glb"));
  const std::vector<std::string> specs{"Walk:0.6", "Run:0.4:mask=b_Spine01_02", "Survey:0.5:additive"};
  std::vector<blend::Layer> layers;
  for (const std::string& t : specs) layers.push_back(blend::parse_layer(t, fox));
  blend::LayerBlend soa(fox, layers);
  const size_t n = fox.skeleton.size();
  const Clip additive = blend::make_additive(fox.clips[layers[2].clip],
                                             blend::reference_pose(fox.skeleton, fox.clips[layers[2].clip],
                                                                   fox.clips[layers[2].clip].start_time()));
  std::vector<SamplingCursor> cursors(3);
  std::vector<std::vector<float>> weights(n);
  double worst = 0;
  for (int f = 0; f <= 90; ++f) {
    const float t = f / 30.0f;
    std::vector<std::vector<Transform>> poses(3, fox.skeleton.rest);
    std::fill(poses[2].begin(), poses[2].end(), Transform{});
    for (int i = 0; i < 3; ++i)
      sample_clip(i == 2 ? additive : fox.clips[layers[i].clip], t, Extrapolation::Loop, cursors[i], poses[i], weights);
    const std::vector<blend::BlendingLayer> normal{{poses[0], 0.6f, {}}, {poses[1], 0.4f, layers[1].mask}};
    const std::vector<blend::BlendingLayer> add{{poses[2], 0.5f, {}}};
    std::vector<Transform> expected(n), got(n);
    blend::BlendingContext ctx;
    blend::BlendingJob job;
    job.layers = normal;
    job.additive_layers = add;
    job.rest = fox.skeleton.rest;
    job.context = &ctx;
    job.output = expected;
    ASSERT_TRUE(job.run());
    soa.pose_at(t, got);
    for (size_t j = 0; j < n; ++j) {
      worst = std::max<double>(worst, (got[j].translation - expected[j].translation).norm() /
                                          std::max(1.0f, expected[j].translation.norm()));
      worst = std::max<double>(worst, (got[j].scale - expected[j].scale).cwiseAbs().maxCoeff());
      worst = std::max<double>(worst, std::abs(std::abs(got[j].rotation.dot(expected[j].rotation)) - 1));
    }
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(BlendCli, PoseWithLayersAgreesWithThreeJsAndWithTheBakedClip) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir d;
  const std::string fox = shell_quote(gltf_asset("Fox.glb"));
  const std::string layers = " --layer Walk:0.7 --layer Run:0.3 --layer Survey:0.5:additive --rotation slerp --threshold 1";
  const CommandResult posed = run_cli("pose " + fox + layers + " --time 0.5 --json");
  ASSERT_EQ(posed.exit_code, 0) << posed.err;
  // three.js: the same layers at each clip's own (looped) time.
  const Scene s = load_scene(gltf_asset("Fox.glb"));
  nlohmann::json spec;
  spec["frames"][0]["layers"] = {
      {{"clip", s.find_clip("Walk")}, {"time", 0.5}, {"weight", 0.7}},
      {{"clip", s.find_clip("Run")}, {"time", 0.5}, {"weight", 0.3}},
      {{"clip", s.find_clip("Survey")}, {"time", 0.5}, {"weight", 0.5}, {"additive", true}}};
  write_json(d.file("spec.json"), spec);
  int code = 0;
  const nlohmann::json ref = nlohmann::json::parse(
      command_stdout("node " + shell_quote(source_path("tools/reference/blend_pose.mjs")) + " " + fox + " " +
                         shell_quote(d.file("spec.json")),
                     &code));
  ASSERT_EQ(code, 0);
  const nlohmann::json ours = nlohmann::json::parse(posed.out);
  const double size = bbox_diagonal(rest_pose(s));
  double worst = 0;
  for (size_t k = 0; k < s.nodes.size(); ++k)
    for (int c = 12; c < 15; ++c)
      worst = std::max(worst, std::abs(ours["nodes"][k]["world"][c].get<double>() - ref[0]["nodes"][k]["world"][c].get<double>()));
  EXPECT_LT(worst, 1e-4 * size);
  // Baked at 30 fps, the key at 0.5 s is the same pose.
  const std::string out = d.file("blend.glb");
  const CommandResult b = run_cli("blend " + fox + layers + " --out " + shell_quote(out) + " --name mix --json");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(b.out)["frames"], 36);  // the run's 1.158 s at 30 fps
  const CommandResult again = run_cli("pose " + shell_quote(out) + " --clip mix --time 0.5 --json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json baked = nlohmann::json::parse(again.out);
  worst = 0;
  for (size_t k = 0; k < s.nodes.size(); ++k)
    for (int c = 0; c < 16; ++c)
      worst = std::max(worst, std::abs(baked["nodes"][k]["world"][c].get<double>() - ours["nodes"][k]["world"][c].get<double>()));
  EXPECT_LT(worst, 1e-5 * size);
  // The Fox keeps its three clips, mesh and skin beside the new one.
  const Scene written = load_scene(out);
  EXPECT_EQ(written.clips.size(), 4u);
  EXPECT_EQ(written.meshes.size(), s.meshes.size());
  EXPECT_EQ(written.images.size(), s.images.size());
}

TEST(BlendCli, BvhOutKeepsTheLayoutAndBadLayersWriteNothing) {
  TempDir d;
  const std::string cmu = shell_quote(shared_path("data/bvh/cmu/01_01.bvh"));
  const std::string out = d.file("out.bvh");
  ASSERT_EQ(run_cli("blend " + cmu + " --layer 0:1 --layer 0:0.5:mask=LeftArm --out " + shell_quote(out)).exit_code, 0);
  const BvhData b = load_bvh(out), src = load_bvh(shared_path("data/bvh/cmu/01_01.bvh"));
  EXPECT_EQ(b.frame_count(), src.frame_count());
  ASSERT_EQ(b.joints.size(), src.joints.size());
  for (size_t k = 0; k < b.joints.size(); ++k) EXPECT_EQ(b.joints[k].channels, src.joints[k].channels);
  const std::string glb = d.file("out.glb");
  for (const std::string& bad : {std::string("--layer Nope"), std::string("--layer 0:mask=LeftArmm"),
                                 std::string("--layer 0:additive"), std::string("--layer 0:nan")}) {
    const CommandResult r = run_cli("blend " + cmu + " " + bad + " --out " + shell_quote(glb));
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_FALSE(contains(r.err, "terminate")) << r.err;
    EXPECT_FALSE(fs::exists(glb)) << bad;
  }
  const CommandResult r = run_cli("blend " + cmu + " --layer 0:mask=LeftArmm --out " + shell_quote(glb));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "LeftArm")) << r.err;
  // A bake too large for memory is refused before anything is allocated.
  const CommandResult big = run_cli("blend " + cmu + " --layer 0 --fps 10000 --duration 1000000 --out " + shell_quote(glb));
  EXPECT_EQ(big.exit_code, 1) << big.err;
  EXPECT_TRUE(contains(big.err, "million keys")) << big.err;
  EXPECT_FALSE(fs::exists(glb));
  // pose and render: the same layer errors, and layers with options they exclude.
  const std::string fox = shell_quote(gltf_asset("Fox.glb")), png = d.file("out.png");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"pose " + fox + " --layer Wlak --time 0.5 --json", "Walk"},
      {"pose " + fox + " --layer Walk --clip Run --time 0.5", "--clip"},
      {"pose " + fox + " --layer Walk --rest", "--rest"},
      {"render " + fox + " --layer Walk:mask=b_Nekc_04 --out " + shell_quote(png), "b_Neck_04"},
      {"render " + fox + " --layer Walk --clip Run --out " + shell_quote(png), "--clip"}};
  for (const auto& [args, fragment] : cases) {
    const CommandResult c = run_cli(args);
    EXPECT_EQ(c.exit_code, 1) << args << "\n" << c.err;
    EXPECT_TRUE(contains(c.err, fragment)) << args << ": " << c.err;
  }
  EXPECT_FALSE(fs::exists(png));
}

}  // namespace
}  // namespace animkit::test
