// The blending job: properties that hold without a reference (single layers, weights summing
// to one, the rest pose below the threshold, hemispheres, masks, additive round trips, bad
// spans), and agreement with three.js's AnimationMixer on the Fox (crossfades, an additive
// layer, a masked upper body).
#include <gtest/gtest.h>

#include "animkit/blend/additive.h"
#include "animkit/blend/blending_job.h"
#include "animkit/io/load.h"
#include "test_support.h"

namespace animkit::test {
namespace {

using blend::BlendingContext;
using blend::BlendingJob;
using blend::BlendingLayer;
using blend::RotationBlend;

std::vector<Transform> random_pose(size_t n, unsigned seed) {
  std::srand(seed);
  std::vector<Transform> p(n);
  for (Transform& t : p) {
    t.translation = Vec3::Random();
    t.rotation = Quat(Eigen::Vector4f::Random()).normalized();
    t.scale = Vec3::Constant(1) + 0.3f * Vec3::Random();
  }
  return p;
}

// The angle between two rotations, well conditioned near 0 (2·atan2(|a − b|, |a + b|) on the
// same hemisphere, in double).
double rotation_angle(const Quat& a, const Quat& b) {
  Eigen::Vector4d x = a.coeffs().cast<double>(), y = b.coeffs().cast<double>();
  if (x.dot(y) < 0) y = -y;
  return 2 * std::atan2((x - y).norm(), (x + y).norm());
}

std::vector<Transform> run_job(const BlendingJob& job_in) {
  std::vector<Transform> out(job_in.rest.size());
  BlendingContext ctx;
  BlendingJob job = job_in;
  job.context = &ctx;
  job.output = out;
  EXPECT_TRUE(job.run());
  return out;
}

TEST(BlendingJob, OneLayerAtFullWeightIsThatLayer) {
  const auto rest = random_pose(70, 1), a = random_pose(70, 2);
  for (RotationBlend mode : {RotationBlend::Nlerp, RotationBlend::Slerp}) {
    const BlendingLayer layers[] = {{a, 1.0f, {}}};
    BlendingJob job;
    job.layers = layers;
    job.rest = rest;
    job.rotation = mode;
    const auto out = run_job(job);
    for (size_t j = 0; j < rest.size(); ++j) {
      EXPECT_LT((out[j].translation - a[j].translation).norm(), 1e-6);
      EXPECT_LT(rotation_angle(out[j].rotation, a[j].rotation), 1e-5);
      EXPECT_LT((out[j].scale - a[j].scale).norm(), 1e-6);
    }
  }
}

TEST(BlendingJob, TwoLayersAreNlerpOrSlerpByTheSecondsShare) {
  const auto rest = random_pose(33, 3), a = random_pose(33, 4);
  auto b = random_pose(33, 5);
  for (size_t j = 0; j < b.size(); j += 2) b[j].rotation.coeffs() *= -1;  // other hemisphere: same rotation
  for (float w : {0.0f, 0.2f, 0.5f, 0.9f}) {
    const BlendingLayer layers[] = {{a, 1 - w, {}}, {b, w, {}}};
    BlendingJob job;
    job.layers = layers;
    job.rest = rest;
    const auto n = run_job(job);
    job.rotation = RotationBlend::Slerp;
    const auto s = run_job(job);
    for (size_t j = 0; j < rest.size(); ++j) {
      const Vec3 t = (1 - w) * a[j].translation + w * b[j].translation;
      EXPECT_LT((n[j].translation - t).norm(), 1e-5);
      EXPECT_LT((s[j].translation - t).norm(), 1e-5);
      Quat qb = b[j].rotation;
      if (a[j].rotation.dot(qb) < 0) qb.coeffs() *= -1;
      Quat nl;
      nl.coeffs() = (1 - w) * a[j].rotation.coeffs() + w * qb.coeffs();
      EXPECT_LT(rotation_angle(n[j].rotation, nl.normalized()), 1e-5) << j << " w " << w;
      EXPECT_LT(rotation_angle(s[j].rotation, a[j].rotation.slerp(w, qb)), 1e-5) << j << " w " << w;
      EXPECT_NEAR(n[j].rotation.norm(), 1, 1e-6);
    }
  }
}

TEST(BlendingJob, TheRestPoseFillsWhatTheLayersLeaveUnderTheThreshold) {
  const auto rest = random_pose(20, 6), a = random_pose(20, 7);
  const BlendingLayer none[] = {{a, 0.0f, {}}};
  BlendingJob job;
  job.layers = none;
  job.rest = rest;
  auto out = run_job(job);
  for (size_t j = 0; j < rest.size(); ++j) {
    EXPECT_LT((out[j].translation - rest[j].translation).norm(), 1e-6);
    EXPECT_LT(rotation_angle(out[j].rotation, rest[j].rotation), 1e-5);
  }
  // 0.04 of a layer under a threshold of 0.1: 40% layer, 60% rest.
  const BlendingLayer small[] = {{a, 0.04f, {}}};
  job.layers = small;
  out = run_job(job);
  for (size_t j = 0; j < rest.size(); ++j)
    EXPECT_LT((out[j].translation - (0.4f * a[j].translation + 0.6f * rest[j].translation)).norm(), 1e-5);
  // Threshold 1 (three.js's rule): 0.3 of a layer, 0.7 of the rest.
  const BlendingLayer partial[] = {{a, 0.3f, {}}};
  job.layers = partial;
  job.threshold = 1;
  out = run_job(job);
  for (size_t j = 0; j < rest.size(); ++j)
    EXPECT_LT((out[j].translation - (0.3f * a[j].translation + 0.7f * rest[j].translation)).norm(), 1e-5);
}

TEST(BlendingJob, AMaskTakesAJointOutOfALayer) {
  const auto rest = random_pose(16, 8), a = random_pose(16, 9), b = random_pose(16, 10);
  std::vector<float> upper(16, 0.0f);
  for (size_t j = 8; j < 16; ++j) upper[j] = 1;
  for (RotationBlend mode : {RotationBlend::Nlerp, RotationBlend::Slerp}) {
    const BlendingLayer layers[] = {{a, 1.0f, {}}, {b, 1.0f, upper}};
    BlendingJob job;
    job.layers = layers;
    job.rest = rest;
    job.rotation = mode;
    const auto out = run_job(job);
    for (size_t j = 0; j < 8; ++j) EXPECT_LT(rotation_angle(out[j].rotation, a[j].rotation), 1e-5);
    for (size_t j = 8; j < 16; ++j)
      EXPECT_LT((out[j].translation - 0.5f * (a[j].translation + b[j].translation)).norm(), 1e-5);
  }
}

TEST(BlendingJob, AnAdditiveClipOverItsReferenceGivesTheClipBack) {
  const Scene fox = load_scene(gltf_asset("Fox.glb"));
  const Clip& survey = fox.clips[fox.find_clip("Survey")];
  const std::vector<Transform> ref = blend::reference_pose(fox.skeleton, survey, 0);
  int dropped = -1;
  const Clip additive = blend::make_additive(survey, ref, &dropped);
  EXPECT_EQ(dropped, 0);
  const size_t n = fox.skeleton.size();
  std::vector<std::vector<float>> weights(n);
  for (float t : {0.4f, 1.7f, 3.0f}) {
    std::vector<Transform> full(fox.skeleton.rest), delta(n);
    SamplingCursor c1, c2;
    sample_clip(survey, t, Extrapolation::Clamp, c1, full, weights);
    sample_clip(additive, t, Extrapolation::Clamp, c2, delta, weights);
    for (RotationBlend mode : {RotationBlend::Nlerp, RotationBlend::Slerp}) {
      const BlendingLayer base[] = {{ref, 1.0f, {}}};
      const BlendingLayer add[] = {{delta, 1.0f, {}}};
      BlendingJob job;
      job.layers = base;
      job.additive_layers = add;
      job.rest = fox.skeleton.rest;
      job.rotation = mode;
      const auto out = run_job(job);
      for (size_t j = 0; j < n; ++j) {
        EXPECT_LT((out[j].translation - full[j].translation).norm(), 1e-4) << j;
        EXPECT_LT(rotation_angle(out[j].rotation, full[j].rotation), 1e-5) << j;
      }
    }
  }
}

TEST(BlendingJob, BadSpansAndWeightsAreRefusedAndLeaveTheOutput) {
  const auto rest = random_pose(10, 11), a = random_pose(10, 12), short_pose = random_pose(9, 13);
  std::vector<Transform> out(10, Transform{});
  out[3].translation = Vec3(7, 7, 7);
  BlendingContext ctx;
  const std::vector<float> bad_mask(10, std::nanf("")), short_mask(3, 1.0f);
  const std::vector<std::vector<BlendingLayer>> bad = {
      {{short_pose, 1.0f, {}}},       {{a, -1.0f, {}}}, {{a, std::nanf(""), {}}},
      {{a, INFINITY, {}}},            {{a, 1.0f, bad_mask}}, {{a, 1.0f, short_mask}}};
  for (const auto& layers : bad) {
    BlendingJob job;
    job.layers = layers;
    job.rest = rest;
    job.context = &ctx;
    job.output = out;
    EXPECT_FALSE(job.validate());
    EXPECT_FALSE(job.run());
    EXPECT_EQ(out[3].translation, Vec3(7, 7, 7));
  }
  const BlendingLayer good[] = {{a, 1.0f, {}}};
  BlendingJob job;
  job.layers = good;
  job.rest = rest;
  job.output = out;
  EXPECT_FALSE(job.validate());  // no context
  job.context = &ctx;
  job.threshold = 0;
  EXPECT_FALSE(job.validate());
  job.threshold = 0.1f;
  job.output = std::span<Transform>(out.data(), 9);
  EXPECT_FALSE(job.validate());
  job.output = out;
  EXPECT_TRUE(job.run());
}

// ------------------------------------------------------------------------------------------
// Against three.js's AnimationMixer (tools/reference/blend_pose.mjs).

struct RefLayer {
  std::string clip;
  float time, weight;
  std::vector<std::string> mask;  // node names; empty: all
  bool additive = false;
};

// Every node's world matrix from animkit's blend of `layers` (three.js's rules: running slerp,
// threshold 1, additive against each clip's first frame).
std::vector<Mat4> animkit_blend(const Scene& s, const std::vector<RefLayer>& layers) {
  const size_t n = s.skeleton.size();
  std::vector<std::vector<Transform>> poses;
  std::vector<std::vector<float>> masks;
  std::vector<std::vector<float>> weights(n);
  std::vector<BlendingLayer> normal, additive;
  poses.reserve(layers.size());
  masks.reserve(layers.size());
  for (const RefLayer& l : layers) {
    const Clip& clip = s.clips[s.find_clip(l.clip)];
    SamplingCursor cursor;
    if (l.additive) {
      const Clip add = blend::make_additive(clip, blend::reference_pose(s.skeleton, clip, 0));
      poses.emplace_back(n);
      sample_clip(add, l.time, Extrapolation::Clamp, cursor, poses.back(), weights);
    } else {
      poses.emplace_back(s.skeleton.rest);
      sample_clip(clip, l.time, Extrapolation::Clamp, cursor, poses.back(), weights);
    }
    masks.emplace_back();
    if (!l.mask.empty()) {
      masks.back().assign(n, 0.0f);
      for (const std::string& name : l.mask) masks.back()[s.skeleton.find(name)] = 1;
    }
    (l.additive ? additive : normal).push_back({poses.back(), l.weight, masks.back()});
  }
  std::vector<Transform> out(n);
  BlendingContext ctx;
  BlendingJob job;
  job.layers = normal;
  job.additive_layers = additive;
  job.rest = s.skeleton.rest;
  job.threshold = 1;
  job.rotation = RotationBlend::Slerp;
  job.context = &ctx;
  job.output = out;
  EXPECT_TRUE(job.run());
  std::vector<Mat4> lm(n), wm(n);
  local_matrices(out, lm);
  local_to_model(s.skeleton.parents, lm, wm);
  std::vector<Mat4> nodes(s.nodes.size());
  for (size_t k = 0; k < s.nodes.size(); ++k) nodes[k] = wm[s.joint_of_node[k]];
  return nodes;
}

TEST(BlendingReference, FoxCrossfadesAdditiveAndMaskedLayersAgreeWithThreeJs) {
  ANIMKIT_REQUIRE_REFERENCE_TOOL();
  const Scene fox = load_scene(gltf_asset("Fox.glb"));
  // The upper body: the spine from b_Spine01_02 and everything below it (neck, head, front legs).
  std::vector<std::string> upper;
  const int spine = fox.skeleton.find("b_Spine01_02");
  ASSERT_GE(spine, 0);
  for (int j = 0; j < fox.skeleton.size(); ++j)
    for (int a = j; a >= 0; a = fox.skeleton.parents[a])
      if (a == spine) {
        upper.push_back(fox.skeleton.names[j]);
        break;
      }
  ASSERT_GE(upper.size(), 8u);
  const std::vector<std::vector<RefLayer>> frames = {
      {{"Walk", 0.3f, 0.75f}, {"Run", 0.5f, 0.25f}},
      {{"Walk", 0.1f, 0.5f}, {"Run", 0.9f, 0.5f}},
      {{"Walk", 0.6f, 0.2f}, {"Run", 0.2f, 0.8f}},
      {{"Walk", 0.45f, 0.4f}, {"Run", 1.0f, 0.35f}},  // total 0.75: the rest pose completes it
      {{"Walk", 0.3f, 1.0f}, {"Survey", 1.4f, 1.0f, {}, true}},
      {{"Walk", 0.5f, 1.0f}, {"Survey", 2.6f, 0.6f, {}, true}},
      {{"Walk", 0.2f, 1.0f}, {"Survey", 2.0f, 1.0f, upper}},
      {{"Run", 0.7f, 1.0f}, {"Survey", 0.8f, 0.5f, upper}, {"Walk", 0.1f, 0.3f, {}, true}},
  };
  nlohmann::json spec;
  for (const auto& layers : frames) {
    nlohmann::json f;
    for (const RefLayer& l : layers) {
      nlohmann::json j = {{"clip", fox.find_clip(l.clip)}, {"time", l.time}, {"weight", l.weight}, {"additive", l.additive}};
      if (!l.mask.empty()) j["mask"] = l.mask;
      f["layers"].push_back(j);
    }
    spec["frames"].push_back(f);
  }
  TempDir d;
  write_json(d.file("spec.json"), spec);
  int code = 0;
  const std::string out = command_stdout("node " + shell_quote(source_path("tools/reference/blend_pose.mjs")) + " " +
                                             shell_quote(gltf_asset("Fox.glb")) + " " + shell_quote(d.file("spec.json")),
                                         &code);
  ASSERT_EQ(code, 0);
  const nlohmann::json ref = nlohmann::json::parse(out);
  ASSERT_EQ(ref.size(), frames.size());
  const double size = bbox_diagonal(rest_pose(fox));
  for (size_t f = 0; f < frames.size(); ++f) {
    auto difference = [&](const std::vector<Mat4>& ours) {
      double worst = 0;
      for (size_t k = 0; k < fox.nodes.size(); ++k) {
        const auto& w = ref[f]["nodes"][k]["world"];
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(ours[k](c, 3) - w[12 + c].get<double>()));
      }
      return worst;
    };
    EXPECT_LT(difference(animkit_blend(fox, frames[f])), 1e-4 * size) << "frame " << f;
    // The blend matters: its first layer alone is far from three.js's answer.
    EXPECT_GT(difference(animkit_blend(fox, {frames[f][0]})), 1e-2 * size) << "frame " << f;
  }
}

}  // namespace
}  // namespace animkit::test
