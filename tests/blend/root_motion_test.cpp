// Root motion out of real takes and back, and crossfades with and without phase sync.
#include <gtest/gtest.h>

#include "animkit/blend/crossfade.h"
#include "animkit/blend/root_motion.h"
#include "animkit/io/load.h"
#include "test_support.h"

namespace animkit::test {
namespace {

std::vector<Eigen::Vector3f> world_positions(const Skeleton& s, std::vector<Transform> locals) {
  std::vector<Mat4> lm(locals.size()), wm(locals.size());
  local_matrices(locals, lm);
  local_to_model(s.parents, lm, wm);
  std::vector<Eigen::Vector3f> p;
  for (const Mat4& m : wm) p.push_back(m.block<3, 1>(0, 3));
  return p;
}

std::vector<Transform> sampled(const Skeleton& s, const Clip& clip, float t) {
  std::vector<Transform> locals(s.rest);
  std::vector<std::vector<float>> weights(s.size());
  SamplingCursor c;
  sample_clip_reference(clip, t, Extrapolation::Clamp, c, locals, weights);
  return locals;
}

double skeleton_size(const Skeleton& s) {
  Eigen::AlignedBox3f box;
  for (const auto& p : world_positions(s, s.rest)) box.extend(p);
  return box.diagonal().norm();
}

TEST(RootMotion, TakenOutOfRealTakesAndPutBackRebuildsThem) {
  for (const char* file : {"data/bvh/cmu/01_01.bvh", "data/bvh/bandai-namco/dataset-1_walk_normal_001.bvh",
                           "data/bvh/bandai-namco/dataset-1_run_normal_001.bvh"}) {
    const Scene s = load_scene(shared_path(file));
    const Clip& clip = s.clips[0];
    const blend::RootMotion rm = blend::extract_root_motion(clip, s.skeleton);
    EXPECT_TRUE(s.skeleton.names[rm.joint] == "Hips" || s.skeleton.names[rm.joint] == "joint_Root")
        << file << ": " << s.skeleton.names[rm.joint];
    const double size = skeleton_size(s.skeleton);
    // It travels: the offset spans more than the skeleton's size.
    Eigen::AlignedBox3f path;
    for (const Vec3& d : rm.offset) path.extend(d);
    EXPECT_GT(path.diagonal().norm(), 0.5 * size) << file;
    double worst = 0, worst_between = 0, stray = 0, heading = 0;
    const Quat first = sampled(s.skeleton, rm.in_place, rm.times.front())[rm.joint].rotation;
    for (size_t k = 0; k + 1 < rm.times.size(); k += 5) {
      for (float t : {rm.times[k], 0.5f * (rm.times[k] + rm.times[k + 1])}) {
        const bool at_key = t == rm.times[k];
        std::vector<Transform> in_place = sampled(s.skeleton, rm.in_place, t);
        // In place: no horizontal travel, no turn about +Y from the first key.
        stray = std::max(stray, static_cast<double>(Eigen::Vector2f(in_place[rm.joint].translation.x(),
                                                                    in_place[rm.joint].translation.z())
                                                        .norm()));
        const Quat d = in_place[rm.joint].rotation * first.conjugate();
        heading = std::max(heading, std::abs(static_cast<double>(2 * std::atan2(d.y(), d.w()))));
        in_place[rm.joint] = rm.apply(t, in_place[rm.joint]);
        const auto a = world_positions(s.skeleton, sampled(s.skeleton, clip, t));
        const auto b = world_positions(s.skeleton, in_place);
        double& w = at_key ? worst : worst_between;
        for (size_t j = 0; j < a.size(); ++j) w = std::max(w, static_cast<double>((a[j] - b[j]).norm()));
      }
    }
    // Exact at the keys; between keys the root's yaw and the in-place rotation interpolate
    // separately, which a frame's worth of turn bounds.
    EXPECT_LT(worst, 1e-5 * size) << file;
    EXPECT_LT(worst_between, 1e-3 * size) << file;
    EXPECT_LT(stray, 1e-6 * size) << file;
    EXPECT_LT(heading, 1e-3) << file;
  }
}

TEST(RootMotion, AClipThatDoesNotTravelOrHasNoTranslationIsSaidSo) {
  const Scene fox = load_scene(gltf_asset("Fox.glb"));
  Clip rot_only = fox.clips[0];
  std::erase_if(rot_only.tracks, [](const Track& t) { return t.path == TrackPath::Translation; });
  expect_input_error([&] { blend::extract_root_motion(rot_only, fox.skeleton, -1, "fox.glb"); },
                     {"fox.glb", "no joint has a translation track"});
}

TEST(Crossfade, WeightsRampAndTimesRunWithoutSync) {
  const Scene fox = load_scene(gltf_asset("Fox.glb"));
  const Clip& walk = fox.clips[fox.find_clip("Walk")];
  const Clip& run = fox.clips[fox.find_clip("Run")];
  const blend::Crossfade fade(walk, run, 0.2f, 0.5f, false);
  for (float e : {0.0f, 0.1f, 0.25f, 0.5f, 0.9f}) {
    const blend::CrossfadeState s = fade.at(e);
    EXPECT_NEAR(s.to_weight, std::min(1.0f, e / 0.5f), 1e-6);
    EXPECT_NEAR(s.from_weight + s.to_weight, 1, 1e-6);
    const float ft = std::fmod(0.2f + e, walk.duration()), tt = std::fmod(e, run.duration());
    EXPECT_NEAR(s.from_time, ft, 1e-5) << e;
    EXPECT_NEAR(s.to_time, tt, 1e-5) << e;
  }
  EXPECT_THROW(blend::Crossfade(walk, run, 0, 0, false), std::invalid_argument);
  EXPECT_THROW(blend::Crossfade(walk, run, 0, std::nanf(""), true), std::invalid_argument);
}

TEST(Crossfade, SyncKeepsTheCyclesInPhaseAndEndsAtTheTargetsSpeed) {
  const Scene fox = load_scene(gltf_asset("Fox.glb"));
  const Clip& walk = fox.clips[fox.find_clip("Walk")];
  const Clip& run = fox.clips[fox.find_clip("Run")];
  ASSERT_GT(std::abs(walk.duration() - run.duration()), 0.1f);  // the warp has work to do
  const float T = 0.8f;
  const blend::Crossfade fade(walk, run, 0.35f, T, true);
  // Starts where the walk is, in phase.
  EXPECT_NEAR(fade.at(0).from_time, 0.35f, 1e-5);
  EXPECT_NEAR(fade.at(0).to_time / run.duration(), 0.35f / walk.duration(), 1e-5);
  const float h = 1e-3f;
  for (float e = 0; e < 2 * T; e += 0.05f) {
    const blend::CrossfadeState s = fade.at(e);
    EXPECT_NEAR(s.from_time / walk.duration(), s.to_time / run.duration(), 1e-5) << e;
  }
  // The walk plays at its own speed as the fade begins, the run at its own at the end.
  auto rate = [&](float e, bool to) {
    const blend::CrossfadeState a = fade.at(e), b = fade.at(e + h);
    float d = (to ? b.to_time - a.to_time : b.from_time - a.from_time) / h;
    return d;
  };
  EXPECT_NEAR(rate(0, false), 1, 1e-2);
  EXPECT_NEAR(rate(T, true), 1, 1e-2);
  EXPECT_NEAR(rate(1.5f * T, true), 1, 1e-2);
}

}  // namespace
}  // namespace animkit::test
