// glTF 2.0 animation samplers (STEP, LINEAR, slerp, CUBICSPLINE), clamping, looping, cursors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "../test_support.h"
#include "animkit/clips/clip.h"
#include "animkit/io/gltf.h"

namespace animkit {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

Track vec3_track(Interpolation interp, std::vector<float> times, std::vector<float> values) {
  Track t;
  t.target = 0;
  t.path = TrackPath::Translation;
  t.interpolation = interp;
  t.width = 3;
  t.times = std::move(times);
  t.values = std::move(values);
  return t;
}

Track rotation_track(std::vector<float> times, const std::vector<Quat>& keys) {
  Track t;
  t.target = 0;
  t.path = TrackPath::Rotation;
  t.interpolation = Interpolation::Linear;
  t.width = 4;
  t.times = std::move(times);
  for (const Quat& q : keys) t.values.insert(t.values.end(), {q.x(), q.y(), q.z(), q.w()});
  return t;
}

Vec3 sample3(const Track& tr, float t) {
  int hint = 0;
  float out[3];
  sample_track(tr, t, hint, out);
  return Vec3(out[0], out[1], out[2]);
}

Quat sample_q(const Track& tr, float t) {
  int hint = 0;
  float out[4];
  sample_track(tr, t, hint, out);
  return Quat(out[3], out[0], out[1], out[2]);
}

Quat about_z(float radians) { return Quat(Eigen::AngleAxisf(radians, Vec3::UnitZ())); }

// Angle of rotation of q about +z (q assumed to be a z rotation; sign of q irrelevant).
float z_angle(const Quat& q) {
  const Quat p = q.w() < 0 ? Quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
  return 2 * std::atan2(p.z(), p.w());
}

// --- LINEAR ------------------------------------------------------------------------------

TEST(LinearSampler, Vec3Midpoint) {
  const Track tr = vec3_track(Interpolation::Linear, {1, 3}, {0, 10, -2, 4, 20, 6});
  EXPECT_TRUE(sample3(tr, 2).isApprox(Vec3(2, 15, 2), 1e-6f)) << sample3(tr, 2).transpose();
  EXPECT_TRUE(sample3(tr, 1.5f).isApprox(Vec3(1, 12.5f, 0), 1e-6f));
  EXPECT_TRUE(sample3(tr, 1).isApprox(Vec3(0, 10, -2), 0));
  EXPECT_TRUE(sample3(tr, 3).isApprox(Vec3(4, 20, 6), 0));
}

TEST(LinearSampler, PiecewiseAcrossSeveralKeys) {
  const Track tr = vec3_track(Interpolation::Linear, {0, 1, 3}, {0, 0, 0, 1, 0, 0, 1, 4, 0});
  EXPECT_NEAR(sample3(tr, 0.25f).x(), 0.25f, 1e-6f);
  EXPECT_TRUE(sample3(tr, 2).isApprox(Vec3(1, 2, 0), 1e-6f));
}

TEST(LinearSampler, RotationIsSlerpWithConstantAngularSpeed) {
  // Cover both slerp code paths: the series one (≤ ~45° between keys) and the exact one.
  for (float total_deg : {10.0f, 60.0f, 90.0f, 120.0f, 170.0f}) {
    const float total = total_deg * kPi / 180;
    const Track tr = rotation_track({0, 2}, {Quat::Identity(), about_z(total)});
    for (float s : {0.1f, 0.25f, 0.5f, 0.75f, 0.9f}) {
      const Quat q = sample_q(tr, 2 * s);
      EXPECT_NEAR(q.norm(), 1, 1e-6f);
      EXPECT_NEAR(z_angle(q), s * total, 2e-6f) << total_deg << "° at s = " << s;
    }
  }
}

TEST(LinearSampler, RotationQuarterOfTheWayIsAQuarterOfTheAngle) {
  // nlerp would give a larger angle than total/4 for s = 0.25 on a wide arc: this separates them.
  const float total = 160 * kPi / 180;
  const Track tr = rotation_track({0, 1}, {Quat::Identity(), about_z(total)});
  EXPECT_NEAR(z_angle(sample_q(tr, 0.25f)), total / 4, 1e-5f);
  const Quat nl = Quat(Quat::Identity().coeffs() * 0.75f + about_z(total).coeffs() * 0.25f).normalized();
  EXPECT_GT(std::abs(z_angle(nl) - total / 4), 1e-2f);  // the test can tell slerp from nlerp
}

TEST(LinearSampler, RotationTakesTheShortestPath) {
  // Key 1 is −q for a +90° rotation: the same rotation, opposite hemisphere.
  const Quat q90 = about_z(kPi / 2);
  const Quat neg(-q90.w(), -q90.x(), -q90.y(), -q90.z());
  const Track tr = rotation_track({0, 1}, {Quat::Identity(), neg});
  for (float s : {0.25f, 0.5f, 0.75f}) {
    const Quat q = sample_q(tr, s);
    EXPECT_NEAR(z_angle(q), s * kPi / 2, 1e-5f) << "s = " << s;  // not the 270° the long way
  }
  // Shortest path also when key 0 is the negated one.
  const Track tr2 = rotation_track({0, 1}, {Quat(-1, 0, 0, 0), q90});
  EXPECT_NEAR(z_angle(sample_q(tr2, 0.5f)), kPi / 4, 1e-5f);
}

TEST(LinearSampler, RotationOutputIsUnitEvenForRoughKeys) {
  Quat a = about_z(0.3f), b = about_z(1.1f);
  a.coeffs() *= 1.0002f;  // 0.707-literal style rounding
  b.coeffs() *= 0.9997f;
  const Track tr = rotation_track({0, 1}, {a, b});
  for (float t : {-1.0f, 0.0f, 0.3f, 0.5f, 1.0f, 2.0f}) EXPECT_NEAR(sample_q(tr, t).norm(), 1, 1e-6f) << t;
}

// --- STEP --------------------------------------------------------------------------------

// The two places the issue measured (keys 90° apart): every rotation track of AnimatedTriangle
// at t = 0.78 and of SimpleSkin at t = 4.27, sampled by the prepared (SoA) cursor, against
// slerp of the file's keys in double precision, within 2e-6 in each rotation-matrix entry.
TEST(LinearSampler, GltfRotationsAreExactSlerpWhereKeysAreFarApart) {
  for (const auto& [file, t] : {std::pair<const char*, float>{"AnimatedTriangle.gltf", 0.78f}, {"SimpleSkin.gltf", 4.27f}}) {
    SCOPED_TRACE(file);
    const Scene s = load_gltf(test::gltf_asset(file));
    const Clip& clip = s.clips[0];
    std::vector<Transform> locals = s.skeleton.rest;
    std::vector<std::vector<float>> weights(s.skeleton.size());
    SamplingCursor cursor;
    sample_clip(clip, t, Extrapolation::Clamp, cursor, locals, weights);
    int checked = 0;
    for (const Track& tr : clip.tracks) {
      if (tr.path != TrackPath::Rotation || tr.interpolation != Interpolation::Linear) continue;
      size_t k = 0;
      while (k + 2 < tr.times.size() && tr.times[k + 1] <= t) ++k;
      if (tr.times.size() < 2 || t < tr.times.front() || t > tr.times.back()) continue;
      const double u = (double(t) - tr.times[k]) / (double(tr.times[k + 1]) - tr.times[k]);
      const float* a = &tr.values[4 * k];
      const Eigen::Quaterniond q0(a[3], a[0], a[1], a[2]), q1(a[7], a[4], a[5], a[6]);
      const Eigen::Matrix3d exact = q0.normalized().slerp(u, q1.normalized()).toRotationMatrix();
      const Eigen::Matrix3d got = locals[tr.target].rotation.cast<double>().toRotationMatrix();
      EXPECT_LT((exact - got).cwiseAbs().maxCoeff(), 2e-6) << "joint " << tr.target;
      ++checked;
    }
    EXPECT_GE(checked, 1);
  }
}

TEST(StepSampler, HoldsThePreviousKey) {
  const Track tr = vec3_track(Interpolation::Step, {0, 1, 2}, {0, 0, 0, 5, 5, 5, 9, 9, 9});
  EXPECT_EQ(sample3(tr, 0), Vec3(0, 0, 0));
  EXPECT_EQ(sample3(tr, 0.999f), Vec3(0, 0, 0));
  EXPECT_EQ(sample3(tr, 1), Vec3(5, 5, 5));  // at a key: that key
  EXPECT_EQ(sample3(tr, 1.5f), Vec3(5, 5, 5));
  EXPECT_EQ(sample3(tr, 1.9999f), Vec3(5, 5, 5));
  EXPECT_EQ(sample3(tr, 2), Vec3(9, 9, 9));
  EXPECT_EQ(sample3(tr, 7), Vec3(9, 9, 9));
}

// --- CUBICSPLINE -------------------------------------------------------------------------

// Keys at t = 1 and t = 3 (t_d = 2), scalar-per-component values, tangents chosen so that
// forgetting the t_d factor changes the result.
TEST(CubicSplineSampler, MatchesTheSpecFormulaByHand) {
  // Per key: in-tangent a, value v, out-tangent b (vec3 each).
  const Vec3 a0(9, 9, 9), v0(1, 2, 3), b0(0.5f, -1, 2);
  const Vec3 a1(-1, 3, 0.25f), v1(4, -2, 5), b1(7, 7, 7);
  std::vector<float> vals;
  for (const Vec3& x : {a0, v0, b0, a1, v1, b1}) vals.insert(vals.end(), {x.x(), x.y(), x.z()});
  const Track tr = vec3_track(Interpolation::CubicSpline, {1, 3}, vals);
  const float td = 2;
  for (float t : {1.0f, 1.5f, 2.0f, 2.6f, 3.0f}) {
    const float s = (t - 1) / td;
    const float s2 = s * s, s3 = s2 * s;
    const Vec3 expected =
        (2 * s3 - 3 * s2 + 1) * v0 + td * (s3 - 2 * s2 + s) * b0 + (-2 * s3 + 3 * s2) * v1 + td * (s3 - s2) * a1;
    EXPECT_TRUE(sample3(tr, t).isApprox(expected, 1e-5f))
        << "t = " << t << ": " << sample3(tr, t).transpose() << " expected " << expected.transpose();
  }
  // At the midpoint the hand value is 0.5 v0 + 0.25 b0 + 0.5 v1 − 0.25 a1.
  const Vec3 mid = 0.5f * v0 + 0.25f * b0 + 0.5f * v1 - 0.25f * a1;
  EXPECT_TRUE(sample3(tr, 2).isApprox(mid, 1e-6f));
  // Without the t_d factor it would be 0.5 v0 + 0.125 b0 + 0.5 v1 − 0.125 a1: different.
  const Vec3 no_td = 0.5f * v0 + 0.125f * b0 + 0.5f * v1 - 0.125f * a1;
  EXPECT_GT((sample3(tr, 2) - no_td).norm(), 0.1f);
  // The in-tangent of key 0 and out-tangent of the last key never matter inside the range,
  // and clamping gives the values, not the tangents.
  EXPECT_TRUE(sample3(tr, 0).isApprox(v0, 0));
  EXPECT_TRUE(sample3(tr, 10).isApprox(v1, 0));
}

TEST(CubicSplineSampler, RotationIsNormalised) {
  Track tr;
  tr.path = TrackPath::Rotation;
  tr.interpolation = Interpolation::CubicSpline;
  tr.width = 4;
  tr.times = {0, 1};
  const Quat q0 = Quat::Identity(), q1 = about_z(1.0f);
  const float tan[4] = {0, 0, 0.5f, 0};
  auto push = [&](const float* p) { tr.values.insert(tr.values.end(), p, p + 4); };
  const float v0[4] = {q0.x(), q0.y(), q0.z(), q0.w()}, v1[4] = {q1.x(), q1.y(), q1.z(), q1.w()};
  push(tan);
  push(v0);
  push(tan);
  push(tan);
  push(v1);
  push(tan);
  for (float t : {0.1f, 0.5f, 0.9f}) EXPECT_NEAR(sample_q(tr, t).norm(), 1, 1e-6f);
}

// --- Clamping and looping -----------------------------------------------------------------

TEST(Clamping, BeforeFirstAndAfterLastKey) {
  const Track tr = vec3_track(Interpolation::Linear, {0.5f, 1.5f}, {1, 1, 1, 3, 3, 3});
  EXPECT_EQ(sample3(tr, -100), Vec3(1, 1, 1));
  EXPECT_EQ(sample3(tr, 0.49f), Vec3(1, 1, 1));
  EXPECT_EQ(sample3(tr, 1.51f), Vec3(3, 3, 3));
  EXPECT_EQ(sample3(tr, 1e6f), Vec3(3, 3, 3));
  const Track one = vec3_track(Interpolation::Linear, {2}, {7, 8, 9});
  EXPECT_EQ(sample3(one, 0), Vec3(7, 8, 9));
  EXPECT_EQ(sample3(one, 5), Vec3(7, 8, 9));
}

Clip clip_1_to_3() {
  Clip c;
  c.name = "c";
  c.tracks.push_back(vec3_track(Interpolation::Linear, {1, 2}, {0, 0, 0, 1, 0, 0}));
  c.tracks.push_back(vec3_track(Interpolation::Linear, {1.5f, 3}, {0, 0, 0, 0, 1, 0}));
  return c;
}

TEST(Clip, StartEndDuration) {
  const Clip c = clip_1_to_3();
  EXPECT_EQ(c.start_time(), 1);
  EXPECT_EQ(c.end_time(), 3);
  EXPECT_EQ(c.duration(), 2);
  const Clip empty;
  EXPECT_EQ(empty.start_time(), 0);
  EXPECT_EQ(empty.end_time(), 0);
}

TEST(Looping, ClipLocalTimeWraps) {
  const Clip c = clip_1_to_3();
  EXPECT_EQ(clip_local_time(c, 7.25f, Extrapolation::Clamp), 7.25f);
  EXPECT_FLOAT_EQ(clip_local_time(c, 1.5f, Extrapolation::Loop), 1.5f);
  EXPECT_FLOAT_EQ(clip_local_time(c, 3.5f, Extrapolation::Loop), 1.5f);
  EXPECT_FLOAT_EQ(clip_local_time(c, 6.25f, Extrapolation::Loop), 2.25f);
  EXPECT_FLOAT_EQ(clip_local_time(c, 0.5f, Extrapolation::Loop), 2.5f);  // before the start wraps upwards
  EXPECT_FLOAT_EQ(clip_local_time(c, -2.0f, Extrapolation::Loop), 2.0f);
  EXPECT_FLOAT_EQ(clip_local_time(c, 1.0f, Extrapolation::Loop), 1.0f);  // the start itself
  EXPECT_FLOAT_EQ(clip_local_time(c, 3.0f, Extrapolation::Loop), 3.0f);  // the end shows the last key
  EXPECT_FLOAT_EQ(clip_local_time(c, 5.0f, Extrapolation::Loop), 3.0f);
  for (float t = -5; t < 9; t += 0.37f) {
    const float u = clip_local_time(c, t, Extrapolation::Loop);
    EXPECT_GE(u, 1.0f);
    EXPECT_LE(u, 3.0f);
  }
}

TEST(Looping, ZeroDurationClipGivesItsStart) {
  Clip c;
  c.tracks.push_back(vec3_track(Interpolation::Linear, {0.5f}, {1, 2, 3}));
  EXPECT_EQ(clip_local_time(c, 12.0f, Extrapolation::Loop), 0.5f);
}

TEST(Looping, SampleClipLoopEqualsSampleAtWrappedTime) {
  const Clip c = clip_1_to_3();
  std::vector<Transform> a(1), b(1);
  std::vector<std::vector<float>> w;
  SamplingCursor ca, cb;
  sample_clip(c, 4.5f, Extrapolation::Loop, ca, a, w);
  sample_clip(c, 2.5f, Extrapolation::Clamp, cb, b, w);
  // Both tracks drive joint 0's translation; the second overwrites the first.
  EXPECT_TRUE(a[0].translation.isApprox(b[0].translation, 1e-6f));
  EXPECT_NEAR(a[0].translation.y(), 2.0f / 3.0f, 1e-6f);
}

TEST(SampleClip, WritesOnlyDrivenComponentsAndResizesWeights) {
  Clip c;
  Track tr = vec3_track(Interpolation::Linear, {0, 1}, {0, 0, 0, 2, 0, 0});
  tr.target = 1;
  c.tracks.push_back(tr);
  Track w;
  w.target = 0;
  w.path = TrackPath::Weights;
  w.width = 2;
  w.times = {0, 1};
  w.values = {0, 1, 1, 0};
  c.tracks.push_back(w);
  std::vector<Transform> locals(2);
  locals[1].rotation = about_z(0.5f);
  locals[1].scale = Vec3(2, 2, 2);
  std::vector<std::vector<float>> weights(2);
  SamplingCursor cur;
  sample_clip(c, 0.5f, Extrapolation::Clamp, cur, locals, weights);
  EXPECT_TRUE(locals[1].translation.isApprox(Vec3(1, 0, 0)));
  EXPECT_TRUE(locals[1].rotation.isApprox(about_z(0.5f)));
  EXPECT_EQ(locals[1].scale, Vec3(2, 2, 2));
  ASSERT_EQ(weights[0].size(), 2u);
  EXPECT_FLOAT_EQ(weights[0][0], 0.5f);
  EXPECT_FLOAT_EQ(weights[0][1], 0.5f);
  EXPECT_TRUE(weights[1].empty());
}

// --- Cursor ------------------------------------------------------------------------------

// A clip of mixed tracks with irregular key spacing, including one with keys much denser than
// the playback frame rate (more than four keys per frame: the cursor's fallback search).
Clip irregular_clip() {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> gap(0.001f, 0.2f), val(-1, 1);
  Clip c;
  auto times = [&](int n, float start, float lo_gap_scale) {
    std::vector<float> t{start};
    for (int k = 1; k < n; ++k) t.push_back(t.back() + gap(rng) * lo_gap_scale);
    return t;
  };
  for (Interpolation interp : {Interpolation::Linear, Interpolation::Step, Interpolation::CubicSpline}) {
    Track tr;
    tr.target = static_cast<int>(c.tracks.size());
    tr.interpolation = interp;
    tr.width = 3;
    tr.times = times(60, 0.1f * c.tracks.size(), 1);
    tr.values.resize(tr.times.size() * 3 * (interp == Interpolation::CubicSpline ? 3 : 1));
    for (float& v : tr.values) v = val(rng);
    c.tracks.push_back(tr);
  }
  Track dense;  // ~1000 keys over ~1 s: about 17 keys per 60 Hz frame
  dense.target = 3;
  dense.width = 3;
  dense.times = times(1000, 0.2f, 0.01f);
  dense.values.resize(dense.times.size() * 3);
  for (float& v : dense.values) v = val(rng);
  c.tracks.push_back(dense);
  Track rot;
  rot.target = 4;
  rot.path = TrackPath::Rotation;
  rot.width = 4;
  rot.times = times(40, 0, 1);
  for (size_t k = 0; k < rot.times.size(); ++k) {
    const Quat q(Eigen::AngleAxisf(val(rng) * 3, Vec3(val(rng), val(rng), 1).normalized()));
    rot.values.insert(rot.values.end(), {q.x(), q.y(), q.z(), q.w()});
  }
  c.tracks.push_back(rot);
  for (const Track& t : c.tracks) t.validate("", "irregular");
  return c;
}

void expect_same_locals(const std::vector<Transform>& a, const std::vector<Transform>& b, float t) {
  for (size_t j = 0; j < a.size(); ++j) {
    EXPECT_EQ(a[j].translation, b[j].translation) << "joint " << j << " t = " << t;
    EXPECT_EQ(a[j].rotation.coeffs(), b[j].rotation.coeffs()) << "joint " << j << " t = " << t;
  }
}

void cursor_matches_fresh_sampling(const Clip& c, size_t joints, const std::vector<float>& times) {
  SamplingCursor cursor;
  cursor.reset(c);
  std::vector<Transform> a(joints), b(joints);
  std::vector<std::vector<float>> wa(joints), wb(joints);
  for (float t : times) {
    sample_clip(c, t, Extrapolation::Clamp, cursor, a, wa);
    SamplingCursor fresh;
    fresh.reset(c);
    sample_clip(c, t, Extrapolation::Clamp, fresh, b, wb);
    expect_same_locals(a, b, t);
    ASSERT_FALSE(::testing::Test::HasFailure()) << "first difference at t = " << t;
  }
}

TEST(Cursor, ForwardPlaybackAt60HzEqualsFreshSampling) {
  const Clip c = irregular_clip();
  std::vector<float> times;
  for (int f = -10; f <= static_cast<int>((c.end_time() + 0.5f) * 60); ++f) times.push_back(f / 60.0f);
  cursor_matches_fresh_sampling(c, 5, times);
}

TEST(Cursor, BackwardJumpsAndRandomSeeksEqualFreshSampling) {
  const Clip c = irregular_clip();
  std::vector<float> times;
  for (int f = 600; f >= -5; f -= 7) times.push_back(f / 60.0f);  // backwards
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-0.5f, c.end_time() + 0.5f);
  for (int i = 0; i < 500; ++i) times.push_back(u(rng));  // random seeks
  for (const Track& tr : c.tracks)
    for (float k : tr.times) times.push_back(k);  // exactly at keys
  cursor_matches_fresh_sampling(c, 5, times);
}

TEST(Cursor, SampleTrackHintMatchesBinarySearchOnEveryInterval) {
  const Clip c = irregular_clip();
  const Track& tr = c.tracks[3];  // the dense one
  int hint = 0;
  for (size_t k = 0; k + 1 < tr.times.size(); ++k) {
    const float t = 0.5f * (tr.times[k] + tr.times[k + 1]);
    float a[3], b[3];
    sample_track(tr, t, hint, a);
    EXPECT_EQ(hint, static_cast<int>(k));
    int fresh = 0;
    sample_track(tr, t, fresh, b);
    EXPECT_EQ(fresh, static_cast<int>(k));
    for (int i = 0; i < 3; ++i) ASSERT_EQ(a[i], b[i]) << "interval " << k;
    // Expected linear value by hand.
    const float s = (t - tr.times[k]) / (tr.times[k + 1] - tr.times[k]);
    for (int i = 0; i < 3; ++i)
      ASSERT_NEAR(a[i], tr.values[3 * k + i] + s * (tr.values[3 * (k + 1) + i] - tr.values[3 * k + i]), 1e-5f);
  }
}

TEST(Cursor, StaleOrForeignHintIsHarmless) {
  const Track tr = vec3_track(Interpolation::Linear, {0, 1, 2, 3}, {0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0});
  for (int hint : {-5, 0, 2, 3, 99}) {
    int h = hint;
    float out[3];
    sample_track(tr, 0.5f, h, out);
    EXPECT_FLOAT_EQ(out[0], 0.5f) << "hint " << hint;
    h = hint;
    sample_track(tr, 2.5f, h, out);
    EXPECT_FLOAT_EQ(out[0], 2.5f) << "hint " << hint;
  }
}

TEST(Cursor, RealClipCesiumManForwardAndBackward) {
  const Scene s = load_gltf(test::gltf_asset("CesiumMan.glb"));
  ASSERT_FALSE(s.clips.empty());
  const Clip& c = s.clips[0];
  std::vector<float> times;
  for (int f = 0; f <= 150; ++f) times.push_back(f / 60.0f);
  for (int f = 150; f >= 0; f -= 3) times.push_back(f / 60.0f);
  cursor_matches_fresh_sampling(c, s.skeleton.size(), times);
}

}  // namespace
}  // namespace animkit
