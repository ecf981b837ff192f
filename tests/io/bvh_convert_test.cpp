// animkit convert with BVH: BVH → glTF is valid (Khronos validator) and poses like the BVH at
// every frame; --scale and --up do what they say; errors exit 1 naming the line.
#include <gtest/gtest.h>

#include "../test_support.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/scene/pose.h"

using namespace animkit;
using test::shell_quote;
using test::TempDir;

namespace {

std::vector<Mat4> node_worlds(const Scene& s, float t) {
  PoseWorkspace ws;
  PosedScene out;
  PoseOptions o;
  o.meshes = false;
  pose_scene(s, s.clips.empty() ? nullptr : &s.clips[0], t, o, ws, out);
  return out.node_world;
}

}  // namespace

TEST(BvhConvert, ToGlbIsValidAndPosesIdenticallyAtEveryFrame) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  TempDir dir;
  for (const char* rel : {"data/bvh/bandai-namco/dataset-1_walk_normal_001.bvh", "data/bvh/bvh-python/test_freebvh.bvh",
                          "data/bvh/fairmotion/sinusoidal.bvh"}) {
    const std::string in = test::shared_path(rel), out = dir.file("out.glb");
    const test::CommandResult r = test::run_cli("convert " + shell_quote(in) + " " + shell_quote(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    int code = -1;
    const std::string report =
        test::command_stdout("node " + shell_quote(test::source_path("tools/reference/validate.mjs")) + " " +
                                 shell_quote(out) + " 2>/dev/null",
                             &code);
    const nlohmann::json v = nlohmann::json::parse(report);
    EXPECT_EQ(v["numErrors"], 0) << rel << v.dump(1);
    const BvhData b = load_bvh(in);
    const Scene bs = bvh_to_scene(b, "clip");
    const Scene gs = load_gltf(out);
    ASSERT_EQ(gs.nodes.size(), bs.nodes.size());
    for (size_t i = 0; i < gs.nodes.size(); ++i) EXPECT_EQ(gs.nodes[i].name, bs.nodes[i].name);
    double worst = 0, size = 1;
    for (int f = 0; f < b.frame_count(); ++f) {
      const float t = static_cast<float>(f * b.frame_time);
      const auto a = node_worlds(bs, t), g = node_worlds(gs, t);
      for (size_t i = 0; i < a.size(); ++i) {
        size = std::max(size, static_cast<double>(a[i].block<3, 1>(0, 3).norm()));
        worst = std::max(worst, static_cast<double>((a[i] - g[i]).cwiseAbs().maxCoeff()));
      }
    }
    EXPECT_LT(worst, 1e-5 * size) << rel;
  }
}

TEST(BvhConvert, ScaleAndUpAxis) {
  TempDir dir;
  const std::string in = test::shared_path("data/bvh/cmu/01_01.bvh");
  ASSERT_EQ(test::run_cli("convert " + shell_quote(in) + " " + shell_quote(dir.file("a.bvh")) + " --scale 0.5 --up z")
                .exit_code,
            0);
  const Scene a = bvh_to_scene(load_bvh(in), "c"), b = bvh_to_scene(load_bvh(dir.file("a.bvh")), "c");
  // Every joint: p' = 0.5 · Rx(−90°) · p.
  const Eigen::Matrix3f R = Eigen::AngleAxisf(-static_cast<float>(EIGEN_PI) / 2, Vec3::UnitX()).toRotationMatrix();
  for (float t : {0.0f, 1.0f, 7.5f}) {
    const auto wa = node_worlds(a, t), wb = node_worlds(b, t);
    for (size_t i = 0; i < wa.size(); ++i) {
      const Vec3 want = 0.5f * (R * wa[i].block<3, 1>(0, 3).eval());
      EXPECT_LT((wb[i].block<3, 1>(0, 3) - want).norm(), 4e-3f) << i << " at " << t;  // 1e-4 of the ~40-unit skeleton
    }
  }
}

TEST(BvhConvert, ResampleAndTrim) {
  TempDir dir;
  const std::string in =
      test::shared_path("data/bvh/bandai-namco/dataset-1_walk_normal_001.bvh");  // 195 frames at 30 fps
  ASSERT_EQ(
      test::run_cli("convert " + shell_quote(in) + " " + shell_quote(dir.file("b.bvh")) + " --fps 60 --start 1 --end 3")
          .exit_code,
      0);
  const BvhData b = load_bvh(dir.file("b.bvh"));
  EXPECT_EQ(b.frame_count(), 121);
  EXPECT_NEAR(b.frame_time, 1.0 / 60, 1e-6);
  EXPECT_EQ(b.channel_count, load_bvh(in).channel_count);  // the input's layout is kept
  const Scene src = bvh_to_scene(load_bvh(in), "c"), out = bvh_to_scene(b, "c");
  const auto w0 = node_worlds(src, 1.5f), w1 = node_worlds(out, 0.5f);
  for (size_t i = 0; i < w0.size(); ++i) EXPECT_LT((w0[i].block<3, 1>(0, 3) - w1[i].block<3, 1>(0, 3)).norm(), 0.05f);
}

TEST(BvhConvert, ErrorsExitOneNamingTheLineAndWriteNothing) {
  TempDir dir;
  test::write_text(dir.file("bad.bvh"),
                   "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\n"
                   "Frames: 1\nFrame Time: 0.1\n1 2\n");
  const test::CommandResult r =
      test::run_cli("convert " + shell_quote(dir.file("bad.bvh")) + " " + shell_quote(dir.file("out.glb")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.bvh: line 10: frame 0 has 2 numbers"), std::string::npos) << r.err;
  EXPECT_EQ(dir.list().size(), 1u);  // only bad.bvh: no output, no temporary
  const test::CommandResult p = test::run_cli("pose " + shell_quote(dir.file("bad.bvh")) + " --frame 0 --json");
  EXPECT_EQ(p.exit_code, 1);
  EXPECT_EQ(test::run_cli("info").exit_code, 2);
}
