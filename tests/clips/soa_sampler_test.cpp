// sample_clip's prepared SoA sampler (clips/clip_sampler.cpp) against the reference sampler
// (track by track, sample_track) and against exact double-precision slerp: random clips of every
// kind of track, forward playback, backward playback, random seeks, exact key times, times
// outside the clip, looping; both the AVX-512 and the portable kernels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "animkit/clips/clip.h"

namespace animkit {
namespace {

std::vector<float> key_times(std::mt19937& rng, int n, float start, float min_gap, float max_gap) {
  std::uniform_real_distribution<float> gap(min_gap, max_gap);
  std::vector<float> t{start};
  for (int k = 1; k < n; ++k) t.push_back(t.back() + gap(rng));
  return t;
}

Quat random_quat(std::mt19937& rng) {
  std::normal_distribution<float> g(0, 1);
  Eigen::Vector4f v(g(rng), g(rng), g(rng), g(rng));
  v.normalize();
  return Quat(v[3], v[0], v[1], v[2]);
}

// A clip with every kind of track: LINEAR and STEP translations, rotations and scales, CUBICSPLINE
// translations and rotations, morph weights, one-key tracks, tracks starting and ending at
// different times, rotation keys from small steps to near-opposite (wide arcs, both hemispheres,
// rough non-unit keys), and a few tracks that drive a property another track drives too.
Clip mixed_clip(unsigned seed, int joints) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> val(-2, 2), start(-0.3f, 0.5f), unit(0, 1);
  Clip c;
  c.name = "mixed";
  auto add = [&](Track tr) { c.tracks.push_back(std::move(tr)); };
  for (int j = 0; j < joints; ++j) {
    const int kind = j % 6;
    const int n = kind == 5 ? 1 : 2 + static_cast<int>(rng() % 40);
    {  // translation
      Track tr;
      tr.target = j;
      tr.path = TrackPath::Translation;
      tr.interpolation = kind == 1   ? Interpolation::Step
                         : kind == 2 ? Interpolation::CubicSpline
                                     : Interpolation::Linear;
      tr.width = 3;
      tr.times = key_times(rng, std::max(n, 2), start(rng), 0.005f, 0.2f);
      if (kind == 5) tr.times.resize(1);
      tr.values.resize(tr.times.size() * 3 * (tr.interpolation == Interpolation::CubicSpline ? 3 : 1));
      for (float& v : tr.values) v = val(rng);
      add(tr);
    }
    {  // rotation
      Track tr;
      tr.target = j;
      tr.path = TrackPath::Rotation;
      tr.interpolation = kind == 3   ? Interpolation::Step
                         : kind == 4 ? Interpolation::CubicSpline
                                     : Interpolation::Linear;
      tr.width = 4;
      tr.times = key_times(rng, n, start(rng), 0.01f, 0.3f);
      Quat q = random_quat(rng);
      const float step = j % 4 == 0 ? 3.0f : j % 4 == 1 ? 0.3f : 1.2f;  // radians between keys, up to ~3
      for (size_t k = 0; k < tr.times.size(); ++k) {
        const int reps = tr.interpolation == Interpolation::CubicSpline ? 3 : 1;
        for (int r = 0; r < reps; ++r) {
          Quat e = q;
          if (k % 5 == 3) e.coeffs() = -e.coeffs();        // the other hemisphere
          if (j % 7 == 2) e.coeffs() *= 0.5f + unit(rng);  // rough keys (not unit length)
          if (reps == 3 && r != 1) e.coeffs() *= 0.1f;     // tangents
          tr.values.insert(tr.values.end(), {e.x(), e.y(), e.z(), e.w()});
        }
        const Eigen::Vector3f axis = Eigen::Vector3f(val(rng), val(rng), val(rng)).normalized();
        q = q * Quat(Eigen::AngleAxisf(step * unit(rng), axis));
      }
      add(tr);
    }
    if (j % 3 == 0) {  // scale
      Track tr;
      tr.target = j;
      tr.path = TrackPath::Scale;
      tr.interpolation = j % 2 ? Interpolation::Step : Interpolation::Linear;
      tr.width = 3;
      tr.times = key_times(rng, n, start(rng), 0.02f, 0.1f);
      for (size_t k = 0; k < tr.times.size() * 3; ++k) tr.values.push_back(0.5f + unit(rng));
      add(tr);
    }
    if (j % 5 == 1) {  // morph weights
      Track tr;
      tr.target = j;
      tr.path = TrackPath::Weights;
      tr.interpolation = j % 2 ? Interpolation::Linear : Interpolation::Step;
      tr.width = 2 + j % 3;
      tr.times = key_times(rng, n, start(rng), 0.02f, 0.1f);
      for (size_t k = 0; k < tr.times.size() * tr.width; ++k) tr.values.push_back(unit(rng));
      add(tr);
    }
  }
  // Tracks driving what an earlier track drives already (the later one wins).
  for (int j = 0; j < joints; j += 4) {
    Track tr = c.tracks[2 * j];  // some track of joint ~j; retarget and change it
    tr.target = j / 2;
    for (float& v : tr.values) v *= 0.5f;
    add(tr);
  }
  for (const Track& t : c.tracks) t.validate("", "mixed");
  return c;
}

double quat_angle(const Quat& a, const Quat& b) {
  Eigen::Vector4d x = a.coeffs().cast<double>(), y = b.coeffs().cast<double>();
  if (x.dot(y) < 0) y = -y;
  return 4 * std::asin(std::min(1.0, (x - y).norm() / 2));  // angle of the rotation a⁻¹b
}

struct Difference {
  double vec = 0, angle = 0, weights = 0;
  bool sizes_match = true;
};

Difference compare(const std::vector<Transform>& a, const std::vector<Transform>& b,
                   const std::vector<std::vector<float>>& wa, const std::vector<std::vector<float>>& wb) {
  Difference d;
  for (size_t j = 0; j < a.size(); ++j) {
    d.vec = std::max<double>(d.vec, (a[j].translation - b[j].translation).cwiseAbs().maxCoeff());
    d.vec = std::max<double>(d.vec, (a[j].scale - b[j].scale).cwiseAbs().maxCoeff());
    d.angle = std::max(d.angle, quat_angle(a[j].rotation, b[j].rotation));
    if (wa[j].size() != wb[j].size()) {
      d.sizes_match = false;
      continue;
    }
    for (size_t i = 0; i < wa[j].size(); ++i) d.weights = std::max<double>(d.weights, std::abs(wa[j][i] - wb[j][i]));
  }
  return d;
}

// Plays `times` through one cursor (the fast sampler, given kernels) and compares every sample
// with the reference sampler on a fresh cursor.
void expect_matches_reference(const Clip& c, int joints, const std::vector<float>& times, Extrapolation mode,
                              bool avx512) {
  SamplingCursor cursor;
  Difference worst;
  for (float t : times) {
    std::vector<Transform> a(joints), b(joints);
    std::vector<std::vector<float>> wa(joints), wb(joints);
    detail::sample_prepared(c, t, mode, cursor, a, wa, avx512);
    SamplingCursor fresh;
    sample_clip_reference(c, t, mode, fresh, b, wb);
    const Difference d = compare(a, b, wa, wb);
    ASSERT_TRUE(d.sizes_match) << "t = " << t;
    ASSERT_LE(d.vec, 1e-6) << "t = " << t;
    ASSERT_LE(d.angle, 1e-6) << "t = " << t;
    ASSERT_EQ(d.weights, 0.0) << "t = " << t;  // the same code (sample_track) on both sides
    worst.vec = std::max(worst.vec, d.vec);
    worst.angle = std::max(worst.angle, d.angle);
  }
  std::printf("  %zu times, %s kernels: max |Δ| translation/scale %.2e, rotation %.2e rad\n", times.size(),
              avx512 && detail::sampler_uses_avx512() ? "AVX-512" : "portable", worst.vec, worst.angle);
}

class SoaSampler : public ::testing::TestWithParam<bool> {};  // parameter: AVX-512 kernels wanted

TEST_P(SoaSampler, ForwardPlaybackAt60HzMatchesReference) {
  const Clip c = mixed_clip(1, 40);
  std::vector<float> times;
  for (int f = -30; f <= static_cast<int>((c.end_time() + 0.5f) * 60); ++f) times.push_back(f / 60.0f);
  expect_matches_reference(c, 40, times, Extrapolation::Clamp, GetParam());
}

TEST_P(SoaSampler, ForwardPlaybackAt1000HzMatchesReference) {  // many samples per key interval
  const Clip c = mixed_clip(2, 24);
  std::vector<float> times;
  for (int f = -100; f <= static_cast<int>((c.end_time() + 0.1f) * 1000); ++f) times.push_back(f / 1000.0f);
  expect_matches_reference(c, 24, times, Extrapolation::Clamp, GetParam());
}

TEST_P(SoaSampler, BackwardPlaybackAndRandomSeeksMatchReference) {
  const Clip c = mixed_clip(3, 33);
  std::vector<float> times;
  for (int f = static_cast<int>((c.end_time() + 0.3f) * 60); f >= -20; --f) times.push_back(f / 60.0f);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(c.start_time() - 1, c.end_time() + 1);
  for (int i = 0; i < 1500; ++i) times.push_back(u(rng));
  // Short hops forward and back around one place.
  for (int i = 0; i < 300; ++i) times.push_back(1.0f + 0.013f * (i % 17) - 0.007f * (i % 5));
  expect_matches_reference(c, 33, times, Extrapolation::Clamp, GetParam());
}

TEST_P(SoaSampler, ExactlyAtEveryKeyAndJustBesideIt) {
  const Clip c = mixed_clip(4, 20);
  std::vector<float> times;
  for (const Track& tr : c.tracks)
    for (float k : tr.times) times.insert(times.end(), {k, std::nextafter(k, -1e9f), std::nextafter(k, 1e9f)});
  std::sort(times.begin(), times.end());
  expect_matches_reference(c, 20, times, Extrapolation::Clamp, GetParam());  // forward
  std::reverse(times.begin(), times.end());
  expect_matches_reference(c, 20, times, Extrapolation::Clamp, GetParam());  // backward
}

TEST_P(SoaSampler, LoopingOverSeveralPeriodsMatchesReference) {
  const Clip c = mixed_clip(5, 30);
  std::vector<float> times;
  for (int f = -200; f <= static_cast<int>(c.duration() * 3.5f * 60); ++f) times.push_back(f / 60.0f);
  for (float t : {c.start_time(), c.end_time(), c.end_time() + c.duration(), -c.duration()}) times.push_back(t);
  expect_matches_reference(c, 30, times, Extrapolation::Loop, GetParam());
}

TEST_P(SoaSampler, TimesFarOutsideAndNonFiniteMatchReference) {
  const Clip c = mixed_clip(6, 12);
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float> times{-1e6f, 1e6f, -1e31f, 1e31f, -inf, inf, 0.5f, -FLT_MAX, FLT_MAX, 0.25f};
  expect_matches_reference(c, 12, times, Extrapolation::Clamp, GetParam());
  expect_matches_reference(c, 12, {0.5f, -1e6f, 1e6f, 0.1f}, Extrapolation::Loop, GetParam());
}

// 30 Hz keys, small steps, like the benchmark: a translation and a rotation on each of 64
// joints (every `skip`-th joint's rotation left out when skip > 0).
Clip realistic_clip(int skip = 0) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> ph(0, 6.28f);
  Clip c;
  for (int j = 0; j < 64; ++j) {
    Track tt, tr;
    tt.target = tr.target = j;
    tt.path = TrackPath::Translation;
    tr.path = TrackPath::Rotation;
    tt.width = 3;
    tr.width = 4;
    const float p = ph(rng);
    Quat prev = Quat::Identity();
    for (int k = 0; k <= 150; ++k) {
      const float t = k / 30.0f;
      tt.times.push_back(t);
      tr.times.push_back(t);
      tt.values.insert(tt.values.end(), {std::sin(t + p), std::cos(2 * t + p), 0.1f * t});
      Quat q(Eigen::AngleAxisf(std::sin(3 * t + p), Eigen::Vector3f(std::cos(p), std::sin(p), 1).normalized()));
      if (q.coeffs().dot(prev.coeffs()) < 0) q.coeffs() = -q.coeffs();
      prev = q;
      tr.values.insert(tr.values.end(), {q.x(), q.y(), q.z(), q.w()});
    }
    c.tracks.push_back(tt);
    if (skip == 0 || j % skip != 0) c.tracks.push_back(tr);
  }
  return c;
}

TEST_P(SoaSampler, RealisticClipLikeTheBenchmark) {  // 30 Hz keys, small steps, 60 Hz playback
  const Clip c = realistic_clip();
  std::vector<float> times;
  for (int f = 0; f <= 3 * 300; ++f) times.push_back(f / 60.0f);
  expect_matches_reference(c, 64, times, Extrapolation::Loop, GetParam());
}

// Sampling into a SoaPose gives the Transform overload's results bit for bit, leaves what no
// track drives as given and the padding as identities: dense clips (16 consecutive joints a
// block: whole-vector stores), clips with gaps (lane by lane), CUBICSPLINE and weights tracks
// (track by track), a pose too short for the clip (the reference sampler), and seeks.
TEST_P(SoaSampler, SoaPoseGetsTheTransformResultsBitForBit) {
  struct Case {
    Clip clip;
    int joints;
  };
  const std::vector<Case> cases{{realistic_clip(), 64}, {realistic_clip(), 80}, {realistic_clip(5), 64},
                                {mixed_clip(3, 40), 40}, {mixed_clip(4, 40), 33}};
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-1, 1);
  for (const Case& k : cases) {
    std::vector<Transform> given(k.joints);
    for (Transform& t : given) {
      t.translation = Vec3(u(rng), u(rng), u(rng));
      t.rotation = random_quat(rng);
      t.scale = Vec3(1 + u(rng), 1 + u(rng), 1 + u(rng));
    }
    std::vector<float> times;
    for (int f = -5; f <= static_cast<int>(k.clip.end_time() * 60) + 5; ++f) times.push_back(f / 60.0f);
    for (int i = 0; i < 40; ++i) times.push_back(2.0f * u(rng) + 1.0f);
    SamplingCursor ca, cb;
    for (float t : times) {
      std::vector<Transform> a = given;
      SoaPose b;
      to_soa(given, b);
      std::vector<std::vector<float>> wa(k.joints), wb(k.joints);
      detail::sample_prepared(k.clip, t, Extrapolation::Loop, ca, a, wa, GetParam());
      detail::sample_prepared(k.clip, t, Extrapolation::Loop, cb, b, wb, GetParam());
      std::vector<Transform> got(k.joints);
      from_soa(b, got);
      for (int j = 0; j < k.joints; ++j) {
        ASSERT_EQ(got[j].translation, a[j].translation) << "joint " << j << ", t = " << t;
        ASSERT_EQ(got[j].rotation.coeffs(), a[j].rotation.coeffs()) << "joint " << j << ", t = " << t;
        ASSERT_EQ(got[j].scale, a[j].scale) << "joint " << j << ", t = " << t;
        ASSERT_EQ(wa[j], wb[j]);
      }
      for (size_t j = k.joints; j < b.stride(); ++j) {
        for (auto c : {SoaPose::Tx, SoaPose::Ty, SoaPose::Tz, SoaPose::Qx, SoaPose::Qy, SoaPose::Qz})
          ASSERT_EQ(b[c][j], 0.0f);
        for (auto c : {SoaPose::Qw, SoaPose::Sx, SoaPose::Sy, SoaPose::Sz}) ASSERT_EQ(b[c][j], 1.0f);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, SoaSampler, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "AVX512" : "Portable"; });

// The branch-free slerp against exact double-precision slerp over every arc, 0° to 179.5° between
// the keys (at 180° the shorter arc is undefined; the wide ones split at their midpoint), both
// hemispheres, s over [0, 1]: glTF's LINEAR rotation sampler to float precision, within 1e-6 rad
// and 2e-6 in every rotation-matrix entry (90° keys included: AnimatedTriangle's and SimpleSkin's).
TEST(SoaSamplerSlerp, ExactSlerpToFloatPrecisionOverEveryArc) {
  std::mt19937 rng(3);
  for (bool avx512 : {true, false}) {
    for (int arc = 0; arc < 360; ++arc) {
      const float angle = static_cast<float>(arc) / 360.0f * std::numbers::pi_v<float>;  // rotation angle, 0..π
      const Quat q0 = random_quat(rng);
      Eigen::Vector3f axis(rng() % 7 - 3.0f, rng() % 5 - 2.0f, 1.0f);
      axis.normalize();
      Quat q1 = q0 * Quat(Eigen::AngleAxisf(angle, axis));
      if (arc % 2) q1.coeffs() = -q1.coeffs();  // the other hemisphere: same rotation
      Clip c;
      Track tr;
      tr.target = 0;
      tr.path = TrackPath::Rotation;
      tr.width = 4;
      tr.times = {0.0f, 1.0f};
      tr.values = {q0.x(), q0.y(), q0.z(), q0.w(), q1.x(), q1.y(), q1.z(), q1.w()};
      c.tracks.push_back(tr);
      SamplingCursor cursor;
      const Eigen::Quaterniond d0 = q0.cast<double>().normalized(), d1 = q1.cast<double>().normalized();
      for (int i = 0; i <= 64; ++i) {
        const float s = i / 64.0f;
        std::vector<Transform> x(1);
        std::vector<std::vector<float>> w(1);
        detail::sample_prepared(c, s, Extrapolation::Clamp, cursor, x, w, avx512);
        const Eigen::Quaterniond exact = d0.slerp(s, d1);  // Eigen: the shorter arc
        ASSERT_LT(quat_angle(x[0].rotation, exact.cast<float>()), 1e-6) << "arc " << angle << " rad, s = " << s;
        const double entries = (x[0].rotation.cast<double>().toRotationMatrix() - exact.toRotationMatrix()).cwiseAbs().maxCoeff();
        ASSERT_LT(entries, 2e-6) << "arc " << angle << " rad, s = " << s << (avx512 ? " (AVX-512)" : " (portable)");
        ASSERT_NEAR(x[0].rotation.norm(), 1.0f, 1e-6f);
      }
    }
  }
}

TEST(SoaSamplerKeys, KeysAndStepsAreReproducedExactly) {
  Clip c;
  Track tr;
  tr.target = 0;
  tr.width = 3;
  tr.times = {0.5f, 1.0f, 1.5f};
  tr.values = {1, 2, 3, -4, 5, 6, 7, -8, 9};
  c.tracks.push_back(tr);
  tr.target = 1;
  tr.interpolation = Interpolation::Step;
  c.tracks.push_back(tr);
  SamplingCursor cursor;
  std::vector<Transform> x(2);
  std::vector<std::vector<float>> w;
  auto at = [&](float t, int j) {
    sample_clip(c, t, Extrapolation::Clamp, cursor, x, w);
    return x[j].translation;
  };
  for (int j : {0, 1}) {
    EXPECT_EQ(at(-3, j), Vec3(1, 2, 3));
    EXPECT_EQ(at(0.5f, j), Vec3(1, 2, 3));
    EXPECT_EQ(at(1.0f, j), Vec3(-4, 5, 6));
    EXPECT_EQ(at(1.5f, j), Vec3(7, -8, 9));
    EXPECT_EQ(at(99, j), Vec3(7, -8, 9));
  }
  EXPECT_EQ(at(1.25f, 1), Vec3(-4, 5, 6));                      // STEP holds
  EXPECT_TRUE(at(1.25f, 0).isApprox(Vec3(1.5f, -1.5f, 7.5f)));  // LINEAR halfway
}

TEST(SoaSamplerCursor, FollowsTheClipItIsGiven) {
  const Clip a = mixed_clip(7, 10), b = mixed_clip(8, 10);
  SamplingCursor cursor;
  for (int i = 0; i < 40; ++i) {
    const Clip& c = i % 3 == 2 ? b : a;
    const float t = 0.05f * i;
    std::vector<Transform> x(10), y(10);
    std::vector<std::vector<float>> wx(10), wy(10);
    sample_clip(c, t, Extrapolation::Clamp, cursor, x, wx);
    SamplingCursor fresh;
    sample_clip_reference(c, t, Extrapolation::Clamp, fresh, y, wy);
    const Difference d = compare(x, y, wx, wy);
    ASSERT_LE(d.vec, 1e-6);
    ASSERT_LE(d.angle, 1e-6);
  }
  // A clip whose track list changed (more tracks) is prepared again.
  Clip c = mixed_clip(9, 10);
  std::vector<Transform> x(10), y(10);
  std::vector<std::vector<float>> wx(10), wy(10);
  sample_clip(c, 0.3f, Extrapolation::Clamp, cursor, x, wx);
  Track extra = c.tracks[0];
  extra.target = 9;
  for (float& v : extra.values) v += 10;
  c.tracks.push_back(extra);
  sample_clip(c, 0.3f, Extrapolation::Clamp, cursor, x, wx);
  SamplingCursor fresh;
  sample_clip_reference(c, 0.3f, Extrapolation::Clamp, fresh, y, wy);
  EXPECT_LE(compare(x, y, wx, wy).vec, 1e-6);
  // After editing keys in place, reset() picks the new keys up.
  for (float& v : c.tracks.back().values) v += 1;
  cursor.reset(c);
  sample_clip(c, 0.3f, Extrapolation::Clamp, cursor, x, wx);
  sample_clip_reference(c, 0.3f, Extrapolation::Clamp, fresh, y, wy);
  EXPECT_LE(compare(x, y, wx, wy).vec, 1e-6);
}

TEST(SoaSamplerCursor, MixingWithTheReferenceSamplerIsHarmless) {
  const Clip a = mixed_clip(11, 12), b = mixed_clip(12, 6);  // b has fewer tracks
  SamplingCursor cursor;
  std::vector<Transform> x(12), y(12);
  std::vector<std::vector<float>> wx(12), wy(12);
  sample_clip(a, 0.4f, Extrapolation::Clamp, cursor, x, wx);
  sample_clip_reference(b, 0.2f, Extrapolation::Clamp, cursor, x, wx);  // resizes the hints
  sample_clip(a, 0.5f, Extrapolation::Clamp, cursor, x, wx);
  SamplingCursor fresh;
  sample_clip_reference(a, 0.5f, Extrapolation::Clamp, fresh, y, wy);
  EXPECT_LE(compare(x, y, wx, wy).vec, 1e-6);
}

TEST(SoaSamplerCursor, CopiedCursorContinuesIndependently) {
  const Clip c = mixed_clip(10, 16);
  SamplingCursor a;
  std::vector<Transform> x(16), y(16);
  std::vector<std::vector<float>> w(16);
  for (int f = 0; f < 30; ++f) sample_clip(c, f / 60.0f, Extrapolation::Clamp, a, x, w);
  SamplingCursor b = a;
  sample_clip(c, 2.0f, Extrapolation::Clamp, a, x, w);
  sample_clip(c, 0.1f, Extrapolation::Clamp, b, y, w);
  sample_clip(c, 2.0f, Extrapolation::Clamp, b, y, w);
  for (int j = 0; j < 16; ++j) {
    EXPECT_EQ(x[j].translation, y[j].translation);
    EXPECT_EQ(x[j].rotation.coeffs(), y[j].rotation.coeffs());
  }
}

}  // namespace
}  // namespace animkit
