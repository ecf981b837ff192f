// Dual quaternion skinning: rigid transforms reproduced, hemisphere alignment, a twisted
// cylinder keeps its volume (LBS does not), scaled joints, normals, threads, pose_scene.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "../test_support.h"
#include "animkit/deform/dual_quaternion_skinning.h"
#include "animkit/deform/skin_buffers.h"
#include "animkit/deform/skinning.h"
#include "animkit/io/gltf.h"

namespace animkit {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

Mat4 rigid(const Vec3& t, const Quat& q) { return trs_matrix(t, q, Vec3::Ones()); }

std::vector<DualQuat> dq_palette(const std::vector<SkinMatrix>& m, std::vector<StretchMatrix>* stretch = nullptr,
                                 bool* non_rigid = nullptr) {
  std::vector<DualQuat> dq(m.size());
  std::vector<StretchMatrix> s(m.size());
  bool nr = false;
  std::string why;
  EXPECT_TRUE(dual_quaternion_palette(m, dq, s, &nr, &why)) << why;
  if (stretch) *stretch = s;
  if (non_rigid) *non_rigid = nr;
  return dq;
}

// Random vertices with 4 influences over `joints` joints.
struct Verts {
  std::vector<float> P, N, W, PO, NO;
  std::vector<uint16_t> J;
  Verts(size_t n, int joints, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1, 1), pos(0.01f, 1);
    for (size_t i = 0; i < 3 * n; ++i) P.push_back(u(rng)), N.push_back(u(rng));
    for (size_t v = 0; v < n; ++v) {
      float w[4], sum = 0;
      for (int k = 0; k < 4; ++k) sum += w[k] = pos(rng);
      for (int k = 0; k < 4; ++k) W.push_back(w[k] / sum), J.push_back(static_cast<uint16_t>(rng() % joints));
    }
    PO.assign(3 * n, NAN);
    NO.assign(3 * n, NAN);
  }
  DualQuatSkinningJob job(std::span<const DualQuat> pal, std::span<const StretchMatrix> st = {}) {
    DualQuatSkinningJob j;
    j.palette = pal;
    j.stretch = st;
    j.joints = J;
    j.weights = W;
    j.in_positions = P;
    j.in_normals = N;
    j.out_positions = PO;
    j.out_normals = NO;
    return j;
  }
};

TEST(DualQuaternionSkinning, ReproducesRigidTransformsExactly) {
  // Every joint the same rigid transform: every vertex moves by it, whatever the weights.
  const Mat4 M = rigid(Vec3(0.5f, -2, 1.25f), Quat(Eigen::AngleAxisf(2.5f, Vec3(1, 2, -0.5f).normalized())));
  const std::vector<SkinMatrix> mats(8, SkinMatrix::from(M));
  const std::vector<DualQuat> pal = dq_palette(mats);
  Verts v(1000, 8, 1);
  const DualQuatSkinningJob job = v.job(pal);
  std::string why;
  ASSERT_TRUE(job.validate(&why)) << why;
  ASSERT_TRUE(job.run());
  for (size_t i = 0; i < 1000; ++i) {
    const Eigen::Vector3f p(v.P[3 * i], v.P[3 * i + 1], v.P[3 * i + 2]), n(v.N[3 * i], v.N[3 * i + 1], v.N[3 * i + 2]);
    const Eigen::Vector3f ep = M.block<3, 3>(0, 0) * p + M.block<3, 1>(0, 3), en = M.block<3, 3>(0, 0) * n;
    EXPECT_LT((Eigen::Vector3f(v.PO[3 * i], v.PO[3 * i + 1], v.PO[3 * i + 2]) - ep).norm(), 2e-6f);
    EXPECT_LT((Eigen::Vector3f(v.NO[3 * i], v.NO[3 * i + 1], v.NO[3 * i + 2]) - en).norm(), 2e-6f);
  }
}

TEST(DualQuaternionSkinning, SingleInfluenceEqualsTheJointMatrix) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<SkinMatrix> mats;
  for (int j = 0; j < 16; ++j)
    mats.push_back(
        SkinMatrix::from(rigid(Vec3(u(rng), u(rng), u(rng)) * 3,
                               Quat(Eigen::AngleAxisf(u(rng) * kPi, Vec3(u(rng), u(rng), 1).normalized())))));
  const std::vector<DualQuat> pal = dq_palette(mats);
  Verts v(500, 16, 4);
  for (size_t i = 0; i < 500; ++i) {
    v.W[4 * i] = 1;
    v.W[4 * i + 1] = v.W[4 * i + 2] = v.W[4 * i + 3] = 0;
  }
  ASSERT_TRUE(v.job(pal).run());
  for (size_t i = 0; i < 500; ++i) {
    const Mat4 M = mats[v.J[4 * i]].to_mat4();
    const Eigen::Vector3f p(v.P[3 * i], v.P[3 * i + 1], v.P[3 * i + 2]);
    EXPECT_LT((Eigen::Vector3f(v.PO[3 * i], v.PO[3 * i + 1], v.PO[3 * i + 2]) -
               (M.block<3, 3>(0, 0) * p + M.block<3, 1>(0, 3)))
                  .norm(),
              5e-6f);
  }
}

TEST(DualQuaternionSkinning, AntipodalQuaternionsAreAligned) {
  // q and −q are the same rotation; flipping a joint's dual quaternion must not change anything.
  std::vector<SkinMatrix> mats = {SkinMatrix::from(rigid(Vec3(0, 1, 0), Quat(Eigen::AngleAxisf(0.3f, Vec3::UnitX())))),
                                  SkinMatrix::from(rigid(Vec3(1, 0, 0), Quat(Eigen::AngleAxisf(2.9f, Vec3::UnitY()))))};
  std::vector<DualQuat> pal = dq_palette(mats);
  Verts a(200, 2, 5), b(200, 2, 5);
  ASSERT_TRUE(a.job(pal).run());
  for (float& x : pal[1].real) x = -x;
  for (float& x : pal[1].dual) x = -x;
  ASSERT_TRUE(b.job(pal).run());
  for (size_t i = 0; i < a.PO.size(); ++i) EXPECT_NEAR(a.PO[i], b.PO[i], 1e-5f);
  // And a vertex half-way between identity and a 350° turn (= −10°) goes the short way: the
  // blend of q(0) and q(350°) is −5°, not 175°.
  mats = {SkinMatrix::from(Mat4::Identity()),
          SkinMatrix::from(rigid(Vec3::Zero(), Quat(Eigen::AngleAxisf(350 * kPi / 180, Vec3::UnitZ()))))};
  pal = dq_palette(mats);
  const std::vector<uint16_t> J = {0, 1, 0, 0};
  const std::vector<float> W = {0.5f, 0.5f, 0, 0}, P = {1, 0, 0};
  std::vector<float> PO(3);
  DualQuatSkinningJob job;
  job.palette = pal;
  job.joints = J;
  job.weights = W;
  job.in_positions = P;
  job.out_positions = PO;
  ASSERT_TRUE(job.run());
  EXPECT_NEAR(std::atan2(PO[1], PO[0]), -5 * kPi / 180, 1e-5f);
}

// A closed cylinder along x from 0 to 2 (radius 0.25), rings × segments, capped; joint 0 at
// the origin, joint 1 at x = 1, weights blending linearly over x ∈ [0.5, 1.5].
struct Cylinder {
  std::vector<float> P;
  std::vector<uint32_t> tris;
  std::vector<uint16_t> J;
  std::vector<float> W;
  Cylinder(int rings = 64, int segs = 48) {
    for (int r = 0; r <= rings; ++r)
      for (int s = 0; s < segs; ++s) {
        const float x = 2.0f * r / rings, a = 2 * kPi * s / segs;
        P.insert(P.end(), {x, 0.25f * std::cos(a), 0.25f * std::sin(a)});
      }
    const uint32_t c0 = static_cast<uint32_t>(P.size() / 3);
    P.insert(P.end(), {0, 0, 0});
    P.insert(P.end(), {2, 0, 0});
    auto id = [&](int r, int s) { return static_cast<uint32_t>(r * segs + (s % segs)); };
    for (int r = 0; r < rings; ++r)
      for (int s = 0; s < segs; ++s)
        tris.insert(tris.end(), {id(r, s), id(r + 1, s + 1), id(r + 1, s), id(r, s), id(r, s + 1), id(r + 1, s + 1)});
    for (int s = 0; s < segs; ++s) {
      tris.insert(tris.end(), {c0, id(0, s + 1), id(0, s)});
      tris.insert(tris.end(), {c0 + 1, id(rings, s), id(rings, s + 1)});
    }
    for (size_t v = 0; v < P.size() / 3; ++v) {
      const float w1 = std::clamp(P[3 * v] - 0.5f, 0.0f, 1.0f);
      J.insert(J.end(), {0, 1, 0, 0});
      W.insert(W.end(), {1 - w1, w1, 0, 0});
    }
  }
  double volume(const std::vector<float>& X) const {
    double v = 0;
    for (size_t t = 0; t < tris.size(); t += 3) {
      const Eigen::Vector3d a(X[3 * tris[t]], X[3 * tris[t] + 1], X[3 * tris[t] + 2]);
      const Eigen::Vector3d b(X[3 * tris[t + 1]], X[3 * tris[t + 1] + 1], X[3 * tris[t + 1] + 2]);
      const Eigen::Vector3d c(X[3 * tris[t + 2]], X[3 * tris[t + 2] + 1], X[3 * tris[t + 2] + 2]);
      v += a.dot(b.cross(c)) / 6;
    }
    return v;
  }
};

TEST(DualQuaternionSkinning, TwistedCylinderKeepsItsVolume) {
  const Cylinder cyl;
  const double v0 = cyl.volume(cyl.P);
  ASSERT_GT(v0, 0);
  // Twist joint 1 by 150° about the cylinder's axis (about x = 1).
  const Mat4 twist = rigid(Vec3::Zero(), Quat(Eigen::AngleAxisf(150 * kPi / 180, Vec3::UnitX())));
  const std::vector<SkinMatrix> mats = {SkinMatrix::from(Mat4::Identity()), SkinMatrix::from(twist)};
  std::vector<float> lbs(cyl.P.size()), dqs(cyl.P.size());
  SkinningJob l;
  l.palette = mats;
  l.joints = cyl.J;
  l.weights = cyl.W;
  l.in_positions = cyl.P;
  l.out_positions = lbs;
  ASSERT_TRUE(l.run());
  const std::vector<DualQuat> pal = dq_palette(mats);
  DualQuatSkinningJob d;
  d.palette = pal;
  d.joints = cyl.J;
  d.weights = cyl.W;
  d.in_positions = cyl.P;
  d.out_positions = dqs;
  ASSERT_TRUE(d.run());
  const double v_lbs = cyl.volume(lbs) / v0, v_dqs = cyl.volume(dqs) / v0;
  RecordProperty("volume_ratio_lbs", std::to_string(v_lbs));
  RecordProperty("volume_ratio_dqs", std::to_string(v_dqs));
  std::printf("twisted cylinder (150 deg): volume / rest volume: LBS %.4f, DQS %.4f\n", v_lbs, v_dqs);
  EXPECT_NEAR(v_dqs, 1.0, 0.01);
  EXPECT_LT(v_lbs, 0.8);
}

TEST(DualQuaternionSkinning, ScaledJointsTwoPhaseAndMirrorsRejected) {
  // Every joint the same scaled transform (uniform 2 and non-uniform): two-phase skinning
  // reproduces it, positions and normal directions.
  for (const Vec3& scale : {Vec3(2, 2, 2), Vec3(1.5f, 0.5f, 1)}) {
    const Mat4 M = trs_matrix(Vec3(1, 2, 3), Quat(Eigen::AngleAxisf(0.7f, Vec3(0, 1, 1).normalized())), scale);
    const std::vector<SkinMatrix> mats(4, SkinMatrix::from(M));
    std::vector<StretchMatrix> st;
    bool non_rigid = false;
    const std::vector<DualQuat> pal = dq_palette(mats, &st, &non_rigid);
    EXPECT_TRUE(non_rigid);
    Verts v(300, 4, 9);
    ASSERT_TRUE(v.job(pal, st).run());
    const Eigen::Matrix3f NM = M.block<3, 3>(0, 0).inverse().transpose();
    for (size_t i = 0; i < 300; ++i) {
      const Eigen::Vector3f p(v.P[3 * i], v.P[3 * i + 1], v.P[3 * i + 2]),
          n(v.N[3 * i], v.N[3 * i + 1], v.N[3 * i + 2]);
      EXPECT_LT((Eigen::Vector3f(v.PO[3 * i], v.PO[3 * i + 1], v.PO[3 * i + 2]) -
                 (M.block<3, 3>(0, 0) * p + M.block<3, 1>(0, 3)))
                    .norm(),
                1e-5f);
      const Eigen::Vector3f got = Eigen::Vector3f(v.NO[3 * i], v.NO[3 * i + 1], v.NO[3 * i + 2]).normalized();
      EXPECT_LT((got - (NM * n).normalized()).norm(), 1e-5f);
    }
  }
  // A mirror has no rotation: rejected with a message naming the entry.
  const std::vector<SkinMatrix> mats = {SkinMatrix::from(Mat4::Identity()),
                                        SkinMatrix::from(trs_matrix(Vec3::Zero(), Quat::Identity(), Vec3(-1, 1, 1)))};
  std::vector<DualQuat> pal(2);
  std::string why;
  EXPECT_FALSE(dual_quaternion_palette(mats, pal, {}, nullptr, &why));
  EXPECT_TRUE(test::contains(why, "skinning matrix 1")) << why;
  EXPECT_TRUE(test::contains(why, "determinant")) << why;
}

TEST(DualQuaternionSkinning, ValidateAndThreads) {
  std::vector<SkinMatrix> mats;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int j = 0; j < 30; ++j)
    mats.push_back(SkinMatrix::from(rigid(Vec3(u(rng), u(rng), u(rng)),
                                          Quat(Eigen::AngleAxisf(3 * u(rng), Vec3(u(rng), 1, u(rng)).normalized())))));
  const std::vector<DualQuat> pal = dq_palette(mats);
  Verts a(20000, 30, 12), b(20000, 30, 12);
  ASSERT_TRUE(a.job(pal).run());
  ASSERT_TRUE(run_parallel(b.job(pal), 3));
  EXPECT_EQ(a.PO, b.PO);
  EXPECT_EQ(a.NO, b.NO);
  b.J[17] = 30;
  std::string why;
  EXPECT_FALSE(b.job(pal).validate(&why));
  EXPECT_TRUE(test::contains(why, "outside the palette")) << why;
  EXPECT_FALSE(run_parallel(b.job(pal), 2));
  DualQuatSkinningJob bad = a.job(pal);
  bad.out_positions = {a.PO.data(), a.PO.size() - 3};
  EXPECT_FALSE(bad.validate(&why));
  EXPECT_FALSE(bad.run());
}

TEST(DualQuaternionSkinning, PosesRealAssetsLikeLinearBlendWhereJointsAreRigid) {
  for (const char* asset : {"CesiumMan.glb", "Fox.glb", "BrainStem.glb"}) {
    const Scene s = load_gltf(test::gltf_asset(asset));
    PoseWorkspace ws;
    PosedScene lbs, dqs;
    PoseOptions o;
    // The rest pose: every skinning matrix is (close to) the identity, so both agree.
    pose_scene(s, nullptr, 0, o, ws, lbs);
    o.skinning = SkinningMethod::DualQuaternion;
    pose_scene(s, nullptr, 0, o, ws, dqs);
    const double diag = test::bbox_diagonal(lbs);
    EXPECT_LT(test::max_pose_difference(lbs, dqs), 1e-4 * diag) << asset;
    // Mid-clip: finite, and close (DQS differs from LBS only where influences disagree).
    const float t = s.clips[0].start_time() + 0.5f * s.clips[0].duration();
    o.skinning = SkinningMethod::Linear;
    pose_scene(s, &s.clips[0], t, o, ws, lbs);
    o.skinning = SkinningMethod::DualQuaternion;
    pose_scene(s, &s.clips[0], t, o, ws, dqs);
    EXPECT_TRUE(test::all_finite(dqs)) << asset;
    EXPECT_LT(test::max_pose_difference(lbs, dqs), 0.1 * diag) << asset;
    for (const PosedMesh& m : dqs.meshes)
      for (const PosedPrimitive& p : m.primitives)
        if (p.normals.rows()) EXPECT_LT((p.normals.rowwise().norm().array() - 1).abs().maxCoeff(), 1e-4) << asset;
  }
}

TEST(DualQuaternionSkinning, SelectableOnThePoseCommandLine) {
  const std::string file = test::shell_quote(test::gltf_asset("CesiumMan.glb"));
  const Scene s = load_gltf(test::gltf_asset("CesiumMan.glb"));
  PoseWorkspace ws;
  PosedScene posed;
  PoseOptions o;
  o.skinning = SkinningMethod::DualQuaternion;
  pose_scene(s, &s.clips[0], 1.0f, o, ws, posed);
  const auto r = test::run_cli("pose " + file + " --time 1 --skinning dqs --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const std::vector<float> got = j["meshes"][0]["primitives"][0]["positions"];
  const Points& want = posed.meshes[0].primitives[0].positions;
  ASSERT_EQ(got.size(), static_cast<size_t>(want.size()));
  for (size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], want.data()[i]) << i;
  const auto lbs = test::run_cli("pose " + file + " --time 1 --skinning lbs --json");
  ASSERT_EQ(lbs.exit_code, 0) << lbs.err;
  EXPECT_NE(lbs.out, r.out);
  EXPECT_EQ(test::run_cli("pose " + file + " --time 1 --skinning rigid --json").exit_code, 0);
  EXPECT_EQ(test::run_cli("pose " + file + " --time 1 --skinning cor").exit_code, 2);
}

// --- The dispatched kernel against the portable one -----------------------------------------
// On a CPU with AVX-512, Run sends rigid 4-influence jobs with palettes of up to 64 joints to
// the hand-written kernel (larger palettes and two-phase jobs run the portable kernels);
// detail::run_dual_quat_skinning_scalar runs the portable kernels whatever the CPU. They must
// agree to float rounding, hemisphere flips and weight ties included, for every palette size,
// vertex count and sub-range.

// Random rigid palette; every third joint's dual quaternion negated (the same transform), so
// the hemisphere alignment has work to do.
std::vector<DualQuat> random_dq_palette(int joints, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<SkinMatrix> mats;
  for (int j = 0; j < joints; ++j) {
    Quat q(u(rng), u(rng), u(rng), u(rng));
    q.normalize();
    mats.push_back(SkinMatrix::from(rigid(2 * Vec3(u(rng), u(rng), u(rng)), q)));
  }
  std::vector<DualQuat> pal = dq_palette(mats);
  for (size_t j = 0; j < pal.size(); j += 3) {
    for (float& x : pal[j].real) x = -x;
    for (float& x : pal[j].dual) x = -x;
  }
  return pal;
}

float max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  float d = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const float e = std::abs(a[i] - b[i]);
    d = std::isnan(e) ? INFINITY : std::max(d, e);
  }
  return d;
}

// Every 5th vertex gets tied weights (the first of the tied slots sets the hemisphere).
void add_ties(Verts& v) {
  for (size_t i = 0; i < v.W.size() / 4; i += 5) {
    v.W[4 * i] = v.W[4 * i + 2] = 0.375f;
    v.W[4 * i + 1] = v.W[4 * i + 3] = 0.125f;
  }
}

TEST(DualQuaternionSkinningKernel, MatchesThePortableKernelForEveryPaletteSizeAndTail) {
  for (int joints : {1, 2, 15, 16, 17, 33, 63, 64, 65, 100}) {
    const std::vector<DualQuat> pal = random_dq_palette(joints, 50 + joints);
    for (size_t n : {1, 2, 15, 16, 17, 31, 33, 47, 250}) {
      Verts v(n, joints, 1000 + joints + unsigned(n));
      add_ties(v);
      const DualQuatSkinningJob job = v.job(pal);
      ASSERT_TRUE(job.validate());
      ASSERT_TRUE(job.run());
      const std::vector<float> kp = v.PO, kn = v.NO;
      std::fill(v.PO.begin(), v.PO.end(), NAN);
      std::fill(v.NO.begin(), v.NO.end(), NAN);
      ASSERT_TRUE(detail::run_dual_quat_skinning_scalar(job));
      // Positions within ~5 of the origin, normals of length ≤ √3.
      EXPECT_LE(max_abs_diff(kp, v.PO), 4e-6f) << joints << " joints, " << n << " vertices";
      EXPECT_LE(max_abs_diff(kn, v.NO), 4e-6f) << joints << " joints, " << n << " vertices";
      DualQuatSkinningJob pos_only = job;
      pos_only.out_normals = {};
      std::vector<float> po(v.PO.size(), NAN);
      pos_only.out_positions = po;
      ASSERT_TRUE(pos_only.run());
      EXPECT_EQ(po, kp) << "positions do not depend on whether normals are skinned";
    }
  }
}

TEST(DualQuaternionSkinningKernel, SubRangesAreBitIdenticalAndTouchOnlyTheirVertices) {
  const size_t n = 1000;
  for (int joints : {3, 64}) {
    const std::vector<DualQuat> pal = random_dq_palette(joints, 70 + joints);
    Verts v(n, joints, 80 + joints);
    ASSERT_TRUE(v.job(pal).run());
    const std::vector<float> whole_p = v.PO, whole_n = v.NO;
    const size_t cuts[] = {0, 1, 4, 21, 22, 100, 517, 998, 1000};
    std::fill(v.PO.begin(), v.PO.end(), NAN);
    std::fill(v.NO.begin(), v.NO.end(), NAN);
    for (size_t i = 0; i + 1 < std::size(cuts); ++i) {
      ASSERT_TRUE(v.job(pal).run(cuts[i], cuts[i + 1]));
      for (size_t u = cuts[i + 1]; u < std::min(n, cuts[i + 1] + 20); ++u)
        ASSERT_TRUE(std::isnan(v.PO[3 * u]) && std::isnan(v.NO[3 * u + 2])) << "vertex " << u << " written early";
    }
    EXPECT_EQ(v.PO, whole_p) << joints;
    EXPECT_EQ(v.NO, whole_n) << joints;
  }
}

TEST(DualQuaternionSkinningKernel, LargeRangesWithUnalignedOutputsMatchThePortableKernel) {
  // ≥ 65536 vertices: the streaming-store path with its aligning partial step (see the LBS test).
  const size_t n = 70001;
  const std::vector<DualQuat> pal = random_dq_palette(64, 90);
  Verts v(n, 64, 91);
  for (size_t po_off : {0, 1, 3}) {
    for (size_t no_off : {0, 5}) {
      std::vector<float> PO(3 * n + 16, NAN), NO(3 * n + 16, NAN), RP(3 * n, NAN), RN(3 * n, NAN);
      DualQuatSkinningJob job = v.job(pal);
      job.out_positions = std::span<float>(PO).subspan(po_off, 3 * n);
      job.out_normals = std::span<float>(NO).subspan(no_off, 3 * n);
      ASSERT_TRUE(job.run());
      DualQuatSkinningJob ref = job;
      ref.out_positions = RP;
      ref.out_normals = RN;
      ASSERT_TRUE(detail::run_dual_quat_skinning_scalar(ref));
      EXPECT_LE(max_abs_diff(std::vector<float>(PO.begin() + po_off, PO.begin() + po_off + 3 * n), RP), 4e-6f);
      EXPECT_LE(max_abs_diff(std::vector<float>(NO.begin() + no_off, NO.begin() + no_off + 3 * n), RN), 4e-6f);
      EXPECT_TRUE(std::isnan(PO[po_off + 3 * n]));
      EXPECT_TRUE(std::isnan(NO[no_off + 3 * n]));
      std::vector<float> P2(PO.size(), NAN);
      job.out_positions = std::span<float>(P2).subspan(po_off, 3 * n);
      ASSERT_TRUE(run_parallel(job, 2));
      EXPECT_EQ(std::vector<float>(P2.begin() + po_off, P2.begin() + po_off + 3 * n),
                std::vector<float>(PO.begin() + po_off, PO.begin() + po_off + 3 * n));  // bit-identical
    }
  }
}

}  // namespace
}  // namespace animkit
