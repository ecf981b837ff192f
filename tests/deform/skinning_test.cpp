// Linear blend and rigid skinning jobs: results, validation, parallel runs.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "../test_support.h"
#include "animkit/deform/skin_buffers.h"
#include "animkit/deform/skinning.h"

namespace animkit {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

Mat4 rigid(const Vec3& t, const Quat& q) {
  Transform x;
  x.translation = t;
  x.rotation = q;
  return x.matrix();
}

Mat4 translation(float x, float y, float z) { return rigid(Vec3(x, y, z), Quat::Identity()); }

// Random vertex data for `n` vertices with `k` influences on a palette of `joints` entries.
struct Data {
  std::vector<float> P, N, W, PO, NO;
  std::vector<uint16_t> J;
  std::vector<SkinMatrix> palette;
  Data(size_t n, int k, int joints, unsigned seed, int used_slots = -1) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1), pos(0.01f, 1);
    P.resize(3 * n);
    N.resize(3 * n);
    for (float& v : P) v = u(rng);
    for (float& v : N) v = u(rng);
    J.resize(k * n);
    W.resize(k * n);
    const int used = used_slots < 0 ? k : used_slots;
    for (size_t v = 0; v < n; ++v) {
      float sum = 0;
      for (int s = 0; s < k; ++s) {
        J[k * v + s] = static_cast<uint16_t>(rng() % joints);
        W[k * v + s] = s < used ? pos(rng) : 0.0f;
        sum += W[k * v + s];
      }
      for (int s = 0; s < k; ++s) W[k * v + s] /= sum;
    }
    for (int j = 0; j < joints; ++j) {
      Transform x;
      x.translation = Vec3(u(rng), u(rng), u(rng));
      x.rotation = Quat(Eigen::AngleAxisf(u(rng) * 3, Vec3(u(rng), u(rng), 1).normalized()));
      palette.push_back(SkinMatrix::from(x.matrix()));
    }
    PO.assign(3 * n, NAN);
    NO.assign(3 * n, NAN);
  }
  SkinningJob job(int k) {
    SkinningJob j;
    j.palette = palette;
    j.influences = k;
    j.joints = J;
    j.weights = W;
    j.in_positions = P;
    j.in_normals = N;
    j.out_positions = PO;
    j.out_normals = NO;
    return j;
  }
};

TEST(SkinMatrix, RoundTripsTheTopThreeRows) {
  const Mat4 m = rigid(Vec3(1, 2, 3), Quat(Eigen::AngleAxisf(0.4f, Vec3::UnitY())));
  EXPECT_EQ(SkinMatrix::from(m).to_mat4(), m);
  const SkinMatrix s = SkinMatrix::from(m);
  EXPECT_EQ(s.m[3], 1);  // row-major: m[r*4+c]; translation in column 3
  EXPECT_EQ(s.m[7], 2);
  EXPECT_EQ(s.m[11], 3);
}

TEST(SkinningPalette, IsWorldTimesInverseBind) {
  const std::vector<Mat4> world{translation(1, 0, 0), rigid(Vec3(0, 2, 0), Quat(Eigen::AngleAxisf(1, Vec3::UnitX())))};
  const std::vector<Mat4> ibm{translation(-1, 0, 0), translation(0, 0, 5)};
  std::vector<SkinMatrix> pal(2);
  skinning_palette(world, ibm, pal);
  for (int i = 0; i < 2; ++i) EXPECT_TRUE(pal[i].to_mat4().isApprox(world[i] * ibm[i], 1e-6f));
  EXPECT_TRUE(pal[0].to_mat4().isApprox(Mat4::Identity()));
}

TEST(LinearBlendSkinning, IdentityPaletteReturnsTheInput) {
  Data d(100, 4, 3, 1);
  for (auto& m : d.palette) m = SkinMatrix::from(Mat4::Identity());
  ASSERT_TRUE(d.job(4).validate());
  ASSERT_TRUE(d.job(4).run());
  for (size_t i = 0; i < d.P.size(); ++i) {
    EXPECT_NEAR(d.PO[i], d.P[i], 1e-6f) << i;
    EXPECT_NEAR(d.NO[i], d.N[i], 1e-6f) << i;
  }
}

TEST(LinearBlendSkinning, SingleJointWithWeightOneIsTheRigidTransform) {
  Data d(64, 4, 1, 2, /*used_slots=*/1);
  const Mat4 m = rigid(Vec3(0.5f, -2, 3), Quat(Eigen::AngleAxisf(2.0f, Vec3(1, 2, 3).normalized())));
  d.palette[0] = SkinMatrix::from(m);
  ASSERT_TRUE(d.job(4).run());
  for (size_t v = 0; v < 64; ++v) {
    const Vec3 p(d.P[3 * v], d.P[3 * v + 1], d.P[3 * v + 2]);
    const Vec3 n(d.N[3 * v], d.N[3 * v + 1], d.N[3 * v + 2]);
    const Vec3 ep = m.block<3, 3>(0, 0) * p + m.block<3, 1>(0, 3), en = m.block<3, 3>(0, 0) * n;
    EXPECT_TRUE(Vec3(d.PO[3 * v], d.PO[3 * v + 1], d.PO[3 * v + 2]).isApprox(ep, 1e-5f)) << v;
    EXPECT_TRUE(Vec3(d.NO[3 * v], d.NO[3 * v + 1], d.NO[3 * v + 2]).isApprox(en, 1e-5f)) << v;
  }
}

TEST(LinearBlendSkinning, HalfAndHalfOfTwoTranslationsIsTheMidpoint) {
  const std::vector<SkinMatrix> pal{SkinMatrix::from(translation(2, 0, 0)), SkinMatrix::from(translation(0, 4, -2))};
  const std::vector<uint16_t> J{0, 1, 0, 0};
  const std::vector<float> W{0.5f, 0.5f, 0, 0};
  const std::vector<float> P{1, 1, 1};
  const std::vector<float> N{0, 0, 1};
  std::vector<float> PO(3), NO(3);
  SkinningJob job;
  job.palette = pal;
  job.joints = J;
  job.weights = W;
  job.in_positions = P;
  job.in_normals = N;
  job.out_positions = PO;
  job.out_normals = NO;
  ASSERT_TRUE(job.validate());
  ASSERT_TRUE(job.run());
  EXPECT_FLOAT_EQ(PO[0], 2);  // (1,1,1) + ((2,0,0) + (0,4,−2)) / 2
  EXPECT_FLOAT_EQ(PO[1], 3);
  EXPECT_FLOAT_EQ(PO[2], 0);
  EXPECT_EQ(NO, N);  // translations do not turn normals
}

TEST(LinearBlendSkinning, NormalsFollowTheRotation) {
  const Quat q(Eigen::AngleAxisf(kPi / 2, Vec3::UnitZ()));
  const std::vector<SkinMatrix> pal{SkinMatrix::from(rigid(Vec3(5, 5, 5), q))};
  const std::vector<uint16_t> J{0, 0, 0, 0};
  const std::vector<float> W{1, 0, 0, 0};
  const std::vector<float> P{1, 0, 0}, N{1, 0, 0};
  std::vector<float> PO(3), NO(3);
  SkinningJob job;
  job.palette = pal;
  job.joints = J;
  job.weights = W;
  job.in_positions = P;
  job.in_normals = N;
  job.out_positions = PO;
  job.out_normals = NO;
  ASSERT_TRUE(job.run());
  EXPECT_NEAR(PO[0], 5, 1e-6f);
  EXPECT_NEAR(PO[1], 6, 1e-6f);
  EXPECT_NEAR(PO[2], 5, 1e-6f);
  EXPECT_NEAR(NO[0], 0, 1e-6f);  // x → y, no translation
  EXPECT_NEAR(NO[1], 1, 1e-6f);
  EXPECT_NEAR(NO[2], 0, 1e-6f);
}

TEST(LinearBlendSkinning, NormalsAreOptional) {
  Data d(10, 4, 2, 3);
  SkinningJob job = d.job(4);
  job.out_normals = {};
  ASSERT_TRUE(job.validate());
  ASSERT_TRUE(job.run());
  for (float v : d.NO) EXPECT_TRUE(std::isnan(v));  // untouched
  for (float v : d.PO) EXPECT_TRUE(std::isfinite(v));
}

TEST(LinearBlendSkinning, EightInfluencesEqualFourWhenTheExtraWeightsAreZero) {
  const size_t n = 500;
  Data d4(n, 4, 6, 4);
  // Same data laid out as 2 sets of 4: the second set has random joints and weight 0.
  std::vector<uint16_t> J8(8 * n);
  std::vector<float> W8(8 * n, 0.0f);
  std::mt19937 rng(8);
  for (size_t v = 0; v < n; ++v)
    for (int s = 0; s < 8; ++s) {
      J8[8 * v + s] = s < 4 ? d4.J[4 * v + s] : static_cast<uint16_t>(rng() % 6);
      W8[8 * v + s] = s < 4 ? d4.W[4 * v + s] : 0.0f;
    }
  std::vector<float> PO8(3 * n), NO8(3 * n);
  SkinningJob j8 = d4.job(4);
  j8.influences = 8;
  j8.joints = J8;
  j8.weights = W8;
  j8.out_positions = PO8;
  j8.out_normals = NO8;
  ASSERT_TRUE(j8.validate());
  ASSERT_TRUE(j8.run());
  ASSERT_TRUE(d4.job(4).run());
  for (size_t i = 0; i < 3 * n; ++i) {
    EXPECT_NEAR(PO8[i], d4.PO[i], 1e-5f) << i;
    EXPECT_NEAR(NO8[i], d4.NO[i], 1e-5f) << i;
  }
  // And a genuinely 8-influence vertex blends all eight.
  const std::vector<SkinMatrix> pal{SkinMatrix::from(translation(8, 0, 0)), SkinMatrix::from(Mat4::Identity())};
  const std::vector<uint16_t> J{0, 1, 1, 1, 1, 1, 1, 0};
  const std::vector<float> W{0.125f, 0.125f, 0.125f, 0.125f, 0.125f, 0.125f, 0.125f, 0.125f};
  const std::vector<float> P{0, 0, 0};
  std::vector<float> PO(3);
  SkinningJob j;
  j.palette = pal;
  j.influences = 8;
  j.joints = J;
  j.weights = W;
  j.in_positions = P;
  j.out_positions = PO;
  ASSERT_TRUE(j.run());
  EXPECT_FLOAT_EQ(PO[0], 2);  // two of eight slots at x = 8
}

TEST(RigidSkinning, FollowsTheHeaviestJoint) {
  const std::vector<SkinMatrix> pal{SkinMatrix::from(translation(1, 0, 0)), SkinMatrix::from(translation(0, 1, 0)),
                                    SkinMatrix::from(translation(0, 0, 1))};
  // v0: joint 2 heaviest; v1: joint 1 heaviest (in slot 3); v2: a tie between slots 0 and 1 → slot 0.
  const std::vector<uint16_t> J{0, 2, 1, 0, 0, 2, 0, 1, 2, 1, 0, 0};
  const std::vector<float> W{0.2f, 0.5f, 0.3f, 0, 0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.5f, 0, 0};
  const std::vector<float> P{0, 0, 0, 0, 0, 0, 0, 0, 0};
  std::vector<float> PO(9);
  SkinningJob job;
  job.method = SkinningMethod::Rigid;
  job.palette = pal;
  job.joints = J;
  job.weights = W;
  job.in_positions = P;
  job.out_positions = PO;
  ASSERT_TRUE(job.validate());
  ASSERT_TRUE(job.run());
  EXPECT_EQ(std::vector<float>(PO.begin(), PO.begin() + 3), (std::vector<float>{0, 0, 1}));
  EXPECT_EQ(std::vector<float>(PO.begin() + 3, PO.begin() + 6), (std::vector<float>{0, 1, 0}));
  EXPECT_EQ(std::vector<float>(PO.begin() + 6, PO.end()), (std::vector<float>{0, 0, 1}));
}

TEST(RigidSkinning, EqualsLinearForOneInfluencePerVertex) {
  Data d(300, 4, 5, 6, /*used_slots=*/1);
  std::vector<float> lin_p(d.PO.size()), lin_n(d.NO.size());
  SkinningJob lin = d.job(4);
  lin.out_positions = lin_p;
  lin.out_normals = lin_n;
  ASSERT_TRUE(lin.run());
  SkinningJob rig = d.job(4);
  rig.method = SkinningMethod::Rigid;
  ASSERT_TRUE(rig.run());
  for (size_t i = 0; i < lin_p.size(); ++i) {
    EXPECT_NEAR(d.PO[i], lin_p[i], 1e-6f);
    EXPECT_NEAR(d.NO[i], lin_n[i], 1e-6f);
  }
}

// --- Validate ----------------------------------------------------------------------------

TEST(SkinningJobValidate, AcceptsAGoodJob) {
  Data d(20, 4, 3, 7);
  std::string why = "unchanged";
  EXPECT_TRUE(d.job(4).validate(&why));
  EXPECT_EQ(why, "unchanged");
}

TEST(SkinningJobValidate, RejectsMismatchedSizes) {
  Data d(20, 4, 3, 7);
  std::string why;
  SkinningJob j = d.job(4);
  j.out_positions = std::span<float>(d.PO).first(30);
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("output positions"), std::string::npos) << why;
  EXPECT_FALSE(j.run());

  j = d.job(4);
  j.in_positions = std::span<const float>(d.P).first(59);
  j.out_positions = std::span<float>(d.PO).first(59);
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("multiple of 3"), std::string::npos) << why;

  j = d.job(4);
  j.weights = std::span<const float>(d.W).first(79);
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("joints/weights"), std::string::npos) << why;
  EXPECT_FALSE(j.run());

  j = d.job(4);
  j.joints = std::span<const uint16_t>(d.J).first(40);
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("joints/weights"), std::string::npos) << why;

  j = d.job(4);
  j.in_normals = std::span<const float>(d.N).first(30);
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("normals"), std::string::npos) << why;

  j = d.job(4);
  j.out_normals = std::span<float>(d.NO).first(30);
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("normals"), std::string::npos) << why;

  j = d.job(4);
  j.influences = 0;
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("influences"), std::string::npos) << why;
}

TEST(SkinningJobValidate, RejectsOverlappingBuffers) {
  Data d(20, 4, 3, 7);
  std::string why;
  SkinningJob j = d.job(4);
  j.out_positions = std::span<float>(d.P);  // in place
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("overlap"), std::string::npos) << why;

  std::vector<float> big(200);
  j = d.job(4);
  j.in_positions = std::span<const float>(big).subspan(0, 60);
  j.out_positions = std::span<float>(big).subspan(59, 60);  // one float shared
  EXPECT_FALSE(j.validate(&why));

  j = d.job(4);
  j.out_normals = std::span<float>(d.P);  // normals written over the input positions
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("overlap"), std::string::npos) << why;

  j = d.job(4);
  j.out_normals = std::span<float>(d.PO);  // both outputs into the same buffer
  EXPECT_FALSE(j.validate(&why));
  EXPECT_NE(why.find("overlap"), std::string::npos) << why;

  // Adjacent but disjoint ranges are fine.
  j = d.job(4);
  j.in_positions = std::span<const float>(big).subspan(0, 60);
  j.out_positions = std::span<float>(big).subspan(60, 60);
  j.in_normals = {};
  j.out_normals = {};
  EXPECT_TRUE(j.validate(&why)) << why;
}

TEST(SkinningJobValidate, RejectsOutOfRangeJoints) {
  Data d(20, 4, 3, 7);
  d.J[4 * 13 + 2] = 3;  // palette has 3 entries
  std::string why;
  EXPECT_FALSE(d.job(4).validate(&why));
  EXPECT_NE(why.find("outside the palette"), std::string::npos) << why;
  EXPECT_TRUE(d.job(4).validate(&why, /*check_joint_indices=*/false));
  EXPECT_FALSE(run_parallel(d.job(4), 2));
}

// --- Parallel ----------------------------------------------------------------------------

TEST(RunParallel, IdenticalToRunOn100kRandomVertices) {
  const size_t n = 100000;
  Data d(n, 4, 30, 10);
  ASSERT_TRUE(d.job(4).run());
  const std::vector<float> serial_p = d.PO, serial_n = d.NO;
  for (int threads : {1, 2, 3, 7}) {
    std::fill(d.PO.begin(), d.PO.end(), NAN);
    std::fill(d.NO.begin(), d.NO.end(), NAN);
    ASSERT_TRUE(run_parallel(d.job(4), threads));
    EXPECT_EQ(d.PO, serial_p) << threads << " threads";  // bit-identical (and no NaN left behind)
    EXPECT_EQ(d.NO, serial_n) << threads << " threads";
  }
  // The generic (8-influence) kernel and rigid skinning as well.
  Data d8(n, 8, 30, 11);
  ASSERT_TRUE(d8.job(8).run());
  const std::vector<float> s8 = d8.PO;
  std::fill(d8.PO.begin(), d8.PO.end(), NAN);
  ASSERT_TRUE(run_parallel(d8.job(8), 3));
  EXPECT_EQ(d8.PO, s8);
  SkinningJob rig = d.job(4);
  rig.method = SkinningMethod::Rigid;
  ASSERT_TRUE(rig.run());
  const std::vector<float> sr = d.PO;
  std::fill(d.PO.begin(), d.PO.end(), NAN);
  ASSERT_TRUE(run_parallel(rig, 4));
  EXPECT_EQ(d.PO, sr);
}

TEST(RunPartial, RangeRunsTouchOnlyTheirVertices) {
  Data d(10, 4, 3, 12);
  ASSERT_TRUE(d.job(4).run(2, 5));
  for (size_t v = 0; v < 10; ++v) EXPECT_EQ(std::isnan(d.PO[3 * v]), v < 2 || v >= 5) << v;
  ASSERT_TRUE(d.job(4).run(8, 1000));  // end clamped to the vertex count
  EXPECT_FALSE(std::isnan(d.PO[27]));
}

// --- The dispatched kernel against the portable one -----------------------------------------
// On a CPU with AVX-512, Run dispatches 4-influence jobs to the hand-written kernel;
// detail::run_skinning_scalar runs the portable kernels whatever the CPU. They must agree to
// float rounding for every palette size (the kernel copies palettes of up to 256 joints into a
// padded stack table and reads larger ones in place), every vertex count (16-vertex steps,
// masked partial steps) and every sub-range; and Run must write exactly its range.

// Random affine palette: rotation, non-uniform scale, shear-free, translation in [-2, 2].
std::vector<SkinMatrix> affine_palette(int joints, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<SkinMatrix> pal;
  for (int j = 0; j < joints; ++j) {
    Quat q(u(rng), u(rng), u(rng), u(rng));
    q.normalize();
    const Vec3 s(1 + 0.3f * u(rng), 1 + 0.3f * u(rng), 1 + 0.3f * u(rng));
    pal.push_back(SkinMatrix::from(trs_matrix(2 * Vec3(u(rng), u(rng), u(rng)), q, s)));
  }
  return pal;
}

// max |a − b| over both outputs; NaN (an output left unwritten) counts as infinite.
float max_diff(const std::vector<float>& a, const std::vector<float>& b) {
  float d = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const float e = std::abs(a[i] - b[i]);
    d = std::isnan(e) ? INFINITY : std::max(d, e);
  }
  return d;
}

TEST(SkinningKernel, MatchesThePortableKernelForEveryPaletteSizeAndTail) {
  for (int joints : {1, 2, 15, 31, 32, 33, 63, 64, 65, 100, 255, 256, 257, 1000}) {
    for (size_t n : {1, 2, 15, 16, 17, 31, 33, 47, 250}) {
      for (SkinningMethod method : {SkinningMethod::Linear, SkinningMethod::Rigid}) {
        Data d(n, 4, joints, 100 + joints + unsigned(n));
        d.palette = affine_palette(joints, 7 * joints + unsigned(n));
        SkinningJob job = d.job(4);
        job.method = method;
        ASSERT_TRUE(job.validate());
        ASSERT_TRUE(job.run());
        const std::vector<float> kp = d.PO, kn = d.NO;
        std::fill(d.PO.begin(), d.PO.end(), NAN);
        std::fill(d.NO.begin(), d.NO.end(), NAN);
        ASSERT_TRUE(detail::run_skinning_scalar(job));
        // Outputs are within ~5 of the origin; float rounding of 12 products and sums.
        EXPECT_LE(max_diff(kp, d.PO), 4e-6f) << joints << " joints, " << n << " vertices";
        EXPECT_LE(max_diff(kn, d.NO), 4e-6f) << joints << " joints, " << n << " vertices";
        // Positions only.
        SkinningJob pos_only = job;
        pos_only.out_normals = {};
        std::vector<float> po(d.PO.size(), NAN);
        pos_only.out_positions = po;
        ASSERT_TRUE(pos_only.run());
        EXPECT_EQ(po, kp) << "positions do not depend on whether normals are skinned";
      }
    }
  }
}

TEST(SkinningKernel, SubRangesAreBitIdenticalAndTouchOnlyTheirVertices) {
  const size_t n = 1000;
  for (int joints : {3, 64, 300}) {
    Data d(n, 4, joints, 200 + joints);
    d.palette = affine_palette(joints, 300 + joints);
    ASSERT_TRUE(d.job(4).run());
    const std::vector<float> whole_p = d.PO, whole_n = d.NO;
    // Uneven pieces: partial steps at both ends, unaligned starts.
    const size_t cuts[] = {0, 1, 4, 21, 22, 100, 517, 998, 1000};
    std::fill(d.PO.begin(), d.PO.end(), NAN);
    std::fill(d.NO.begin(), d.NO.end(), NAN);
    for (size_t i = 0; i + 1 < std::size(cuts); ++i) {
      ASSERT_TRUE(d.job(4).run(cuts[i], cuts[i + 1]));
      for (size_t v = cuts[i + 1]; v < std::min(n, cuts[i + 1] + 20); ++v)
        ASSERT_TRUE(std::isnan(d.PO[3 * v]) && std::isnan(d.NO[3 * v + 2])) << "vertex " << v << " written early";
    }
    EXPECT_EQ(d.PO, whole_p) << joints;
    EXPECT_EQ(d.NO, whole_n) << joints;
  }
}

TEST(SkinningKernel, LargeRangesWithUnalignedOutputsMatchThePortableKernel) {
  // ≥ 65536 vertices take the streaming-store path, which first aligns the position output to
  // 64 bytes with a partial step; outputs offset by 0..3 floats, normals offset differently
  // (then the kernel falls back to ordinary stores).
  const size_t n = 70001;
  Data d(n + 8, 4, 64, 400);
  d.palette = affine_palette(64, 401);
  for (size_t po_off : {0, 1, 2, 3}) {
    for (size_t no_off : {0, 5}) {
      std::vector<float> PO(3 * n + 16, NAN), NO(3 * n + 16, NAN), RP(3 * n, NAN), RN(3 * n, NAN);
      SkinningJob job = d.job(4);
      job.joints = job.joints.first(4 * n);
      job.weights = job.weights.first(4 * n);
      job.in_positions = job.in_positions.first(3 * n);
      job.in_normals = job.in_normals.first(3 * n);
      job.out_positions = std::span<float>(PO).subspan(po_off, 3 * n);
      job.out_normals = std::span<float>(NO).subspan(no_off, 3 * n);
      ASSERT_TRUE(job.run());
      SkinningJob ref = job;
      ref.out_positions = RP;
      ref.out_normals = RN;
      ASSERT_TRUE(detail::run_skinning_scalar(ref));
      EXPECT_LE(max_diff(std::vector<float>(PO.begin() + po_off, PO.begin() + po_off + 3 * n), RP), 4e-6f) << po_off;
      EXPECT_LE(max_diff(std::vector<float>(NO.begin() + no_off, NO.begin() + no_off + 3 * n), RN), 4e-6f) << no_off;
      for (size_t i = 0; i < po_off; ++i) EXPECT_TRUE(std::isnan(PO[i]));
      EXPECT_TRUE(std::isnan(PO[po_off + 3 * n]));
      EXPECT_TRUE(std::isnan(NO[no_off + 3 * n]));
      // And split over threads, bit-identical to one Run.
      std::vector<float> P2(PO.size(), NAN), N2(NO.size(), NAN);
      job.out_positions = std::span<float>(P2).subspan(po_off, 3 * n);
      job.out_normals = std::span<float>(N2).subspan(no_off, 3 * n);
      ASSERT_TRUE(run_parallel(job, 3));
      EXPECT_EQ(std::vector<float>(P2.begin() + po_off, P2.begin() + po_off + 3 * n),
                std::vector<float>(PO.begin() + po_off, PO.begin() + po_off + 3 * n));
    }
  }
}

}  // namespace
}  // namespace animkit
