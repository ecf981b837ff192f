// The SoA blending job gives BlendingJob's nlerp results: random poses, masks, thresholds,
// additive layers, weights that leave room for the rest pose; and refuses what BlendingJob does.
#include <gtest/gtest.h>

#include <random>

#include "animkit/blend/soa_blending_job.h"
#include "test_support.h"

namespace animkit::test {
namespace {

using namespace animkit::blend;

std::vector<Transform> random_pose(std::mt19937& g, size_t n) {
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Transform> p(n);
  for (Transform& t : p) {
    t.translation = Vec3(u(g), u(g), u(g));
    t.rotation = Quat(u(g), u(g), u(g), u(g)).normalized();
    t.scale = Vec3(1 + 0.3f * u(g), 1 + 0.3f * u(g), 1 + 0.3f * u(g));
  }
  return p;
}

TEST(SoaPose, RoundTripsTransforms) {
  std::mt19937 g(3);
  const auto p = random_pose(g, 37);
  SoaPose s;
  to_soa(p, s);
  EXPECT_EQ(s.joints(), 37u);
  EXPECT_EQ(s.stride(), 48u);
  std::vector<Transform> back(37);
  from_soa(s, back);
  for (size_t j = 0; j < p.size(); ++j) {
    EXPECT_EQ(back[j].translation, p[j].translation);
    EXPECT_EQ(back[j].rotation.coeffs(), p[j].rotation.coeffs());
    EXPECT_EQ(back[j].scale, p[j].scale);
  }
}

TEST(SoaBlendingJob, AgreesWithBlendingJob) {
  std::mt19937 g(7);
  for (size_t n : {1u, 5u, 16u, 64u, 67u}) {
    const auto rest = random_pose(g, n);
    std::vector<std::vector<Transform>> poses;
    for (int i = 0; i < 4; ++i) poses.push_back(random_pose(g, n));
    std::vector<float> mask(n);
    for (size_t j = 0; j < n; ++j) mask[j] = j % 3 == 0 ? 0.0f : 0.7f;
    struct Case {
      std::vector<float> weights;
      bool masked, additive;
      float threshold;
    };
    for (const Case& c : std::vector<Case>{{{1}, false, false, 0.1f},
                                            {{0.3f, 0.7f}, false, false, 0.1f},
                                            {{0.2f, 0.5f, 0.9f}, false, false, 0.1f},
                                            {{0.05f, 0.02f}, false, false, 0.1f},
                                            {{0.3f, 0.4f}, false, false, 1.0f},
                                            {{0.5f, 0.5f, 0.5f}, true, false, 0.1f},
                                            {{0.6f, 0.4f}, false, true, 0.1f},
                                            {{0, 0}, false, false, 0.1f}}) {
      std::vector<BlendingLayer> aos;
      std::vector<SoaPose> soa(poses.size());
      std::vector<SoaBlendingLayer> sl;
      for (size_t i = 0; i < c.weights.size(); ++i) {
        const std::span<const float> m = c.masked && i == 1 ? std::span<const float>(mask) : std::span<const float>();
        aos.push_back({poses[i], c.weights[i], m});
        to_soa(poses[i], soa[i]);
        sl.push_back({&soa[i], c.weights[i], m});
      }
      std::vector<BlendingLayer> aos_add;
      std::vector<SoaBlendingLayer> soa_add;
      SoaPose add_pose;
      if (c.additive) {
        aos_add.push_back({poses[3], 0.6f, mask});
        to_soa(poses[3], add_pose);
        soa_add.push_back({&add_pose, 0.6f, mask});
      }
      std::vector<Transform> expected(n);
      BlendingContext ctx1, ctx2;
      BlendingJob a;
      a.layers = aos;
      a.additive_layers = aos_add;
      a.rest = rest;
      a.threshold = c.threshold;
      a.context = &ctx1;
      a.output = expected;
      ASSERT_TRUE(a.run());
      SoaPose rest_soa, out(n);
      to_soa(rest, rest_soa);
      SoaBlendingJob b;
      b.layers = sl;
      b.additive_layers = soa_add;
      b.rest = &rest_soa;
      b.threshold = c.threshold;
      b.context = &ctx2;
      b.output = &out;
      ASSERT_TRUE(b.run());
      std::vector<Transform> got(n);
      from_soa(out, got);
      for (size_t j = 0; j < n; ++j) {
        EXPECT_LT((got[j].translation - expected[j].translation).norm(), 1e-5) << n << " " << j;
        EXPECT_LT((got[j].scale - expected[j].scale).norm(), 1e-5) << n << " " << j;
        EXPECT_GT(std::abs(got[j].rotation.dot(expected[j].rotation)), 1 - 1e-6) << n << " " << j;
        EXPECT_NEAR(got[j].rotation.norm(), 1, 1e-5);
      }
    }
  }
}

TEST(SoaBlendingJob, RefusesWhatDoesNotFit) {
  SoaPose rest(10), out(10), short_pose(9), a(10);
  BlendingContext ctx;
  const std::vector<float> bad(10, -1.0f);
  for (const SoaBlendingLayer& l : std::vector<SoaBlendingLayer>{
           {&short_pose, 1, {}}, {&a, -1, {}}, {&a, std::nanf(""), {}}, {&a, 1, bad}, {nullptr, 1, {}}, {&out, 1, {}}}) {
    SoaBlendingJob job;
    job.layers = {&l, 1};
    job.rest = &rest;
    job.context = &ctx;
    job.output = &out;
    EXPECT_FALSE(job.run());
  }
  SoaBlendingLayer ok{&a, 1, {}};
  SoaBlendingJob job;
  job.layers = {&ok, 1};
  job.rest = &rest;
  job.output = &out;
  EXPECT_FALSE(job.run());  // no context
  job.context = &ctx;
  EXPECT_TRUE(job.run());
}

}  // namespace
}  // namespace animkit::test
