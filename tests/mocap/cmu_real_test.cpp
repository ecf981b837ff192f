// Real markers: CMU take 01_01 (41 markers, 120 Hz, 2751 frames) solved onto CMU's own
// skeleton for that take, compared with CMU's own solution of the same take (the cgspeed BVH
// conversion of its AMC: BVH frame k+1 = C3D frame k, manifest) after aligning the heading.
// data/markersets/cmu41_subject01.json is regenerated with
//   ANIMKIT_UPDATE_MARKERSETS=1 build/tests/mocap_tests --gtest_filter='CmuReal.Subject*'
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <cstdlib>

#include "../test_support.h"
#include "animkit/core/file_io.h"
#include "animkit/io/asf.h"
#include "animkit/io/bvh.h"
#include "animkit/io/c3d.h"
#include "animkit/mocap/batch_smoother.h"
#include "animkit/mocap/calibrate.h"
#include "animkit/mocap/joint_freedom.h"
#include "animkit/mocap/synthetic.h"
#include "animkit/mocap/tracker.h"

namespace animkit::mocap {
namespace {

constexpr double kMetresPerUnit = 0.0254 / 0.45;  // CMU units: 1/0.45 inch
constexpr int kCalibrationLast = 239;             // the first 2 s calibrate; the rest is judged

// The rotation about +Y and translation that best map a's joints onto b's (least squares over
// every frame and joint).
Eigen::Isometry3d heading_alignment(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                    const std::vector<int>& joints) {
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  size_t n = 0;
  for (int f = 0; f < a.rows(); ++f)
    for (int j : joints) ca += a.block<1, 3>(f, 3 * j).transpose(), cb += b.block<1, 3>(f, 3 * j).transpose(), ++n;
  ca /= double(n), cb /= double(n);
  double sxx = 0, sxz = 0;  // 2-D Procrustes in the ground plane (x, z)
  for (int f = 0; f < a.rows(); ++f)
    for (int j : joints) {
      const Eigen::Vector3d p = a.block<1, 3>(f, 3 * j).transpose() - ca, q = b.block<1, 3>(f, 3 * j).transpose() - cb;
      sxx += p.x() * q.x() + p.z() * q.z();
      sxz += p.z() * q.x() - p.x() * q.z();
    }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(std::atan2(sxz, sxx), Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = cb - T.linear() * ca;
  return T;
}

struct Cmu {
  Scene scene;
  MarkerTrajectories markers;  // skeleton units, Y-up
  Clip solution;               // CMU's, from BVH frame 1 on: sample k is C3D frame k
  Eigen::MatrixXd theirs;      // its joint positions at the marker frames
  std::vector<int> joints;     // the joints compared (not the finger and thumb stubs)
};

// CMU's solution of the take on `scene`'s skeleton: its clip from frame 1 on (sample k is C3D
// frame k), the joint positions at the marker frames, and the joints compared — all but the
// hands' stubs (`hand_stub` names them) and the tips.
Cmu cmu_solution(Scene scene, MarkerTrajectories markers, bool (*hand_stub)(const std::string&)) {
  Cmu x;
  x.scene = std::move(scene);
  x.markers = std::move(markers);
  x.solution = x.scene.clips[0];
  for (Track& tr : x.solution.tracks) {  // drop frame 0, the converter's rest frame
    tr.times.erase(tr.times.begin());
    tr.values.erase(tr.values.begin(), tr.values.begin() + tr.width);
  }
  const Skeleton& sk = x.scene.skeleton;
  x.theirs = joint_positions_of(sk, x.solution, x.markers.frame_count(), 1.0 / x.scene.clips[0].sample_period);
  for (int j = 0; j < sk.size(); ++j) {
    const std::string& n = sk.names[j];
    if (!hand_stub(n) && !(n.size() > 4 && n.substr(n.size() - 4) == "_end")) x.joints.push_back(j);
  }
  return x;
}

const Cmu& cmu() {
  static const Cmu c = [] {
    const std::string dir = test::shared_path("data/");
    return cmu_solution(
        bvh_to_scene(load_bvh(dir + "bvh/cmu/01_01.bvh"), "01_01"),
        to_scene_frame(load_c3d(dir + "markers/cmu_01_01/01_01.c3d").markers, kMetresPerUnit, 'z'),
        [](const std::string& n) { return n.find("Finger") != std::string::npos || n.find("Thumb") != std::string::npos; });
  }();
  return c;
}

// The same take against CMU's own solution on its own skeleton: 01.asf driven by 01_01.amc
// (AMC frame k+1 = C3D frame k, as the BVH). The cgspeed BVH conversion drops the lengths of
// the thorax and the wrists (tests/io/asf_test.cpp): its shoulders sit 11.7 cm from the ASF's,
// whose the markers follow.
const Cmu& cmu_asf() {
  static const Cmu c = [] {
    return cmu_solution(load_acclaim_scene(test::shared_path("data/markers/cmu_01_01/01_01.amc")), cmu().markers,
                        [](const std::string& n) {
                          return n.find("finger") != std::string::npos || n.find("thumb") != std::string::npos ||
                                 n == "lhand" || n == "rhand";
                        });
  }();
  return c;
}

struct CmuSolve {
  double mean_joint_m = 0, worst_frame_m = 0;  ///< joint distance to CMU's solution, aligned, judged frames
  double frames_rms_under_2cm = 0, frames_max_under_4cm = 0;
  double median_rms_m = 0;  ///< of the judged frames' marker RMS
  double heading_deg = 0;
};

// Solves the take with `set` (calibrated first on frames 0..239 if `calibrate`; offsets the set
// gives are refined there too when `known_sigma_m` > 0), then compares frames from `judge_from`
// on with CMU's solution.
// `skeleton` (default CMU's) is the one solved, with its segments scaled by the calibration
// when `bone_scales` (their scales returned in `scales`).
CmuSolve solve(const MarkerSet& set0, bool calibrate, int judge_from, const std::string& label,
               Eigen::Isometry3d* alignment = nullptr, double guess_sigma_m = 0.01, double known_sigma_m = 0,
               bool smooth = false, const Skeleton* skeleton = nullptr, bool bone_scales = false,
               std::vector<double>* scales = nullptr, std::pair<int, int> range = {0, kCalibrationLast},
               const Cmu& c = cmu(), const std::vector<JointFreedom>& joints = {}) {
  Skeleton sk = skeleton ? *skeleton : c.scene.skeleton;
  const MarkerTrajectories& m = c.markers;
  const std::vector<int> columns = bind_markers(set0, m, "01_01.c3d");
  MarkerSet set = set0;
  if (calibrate) {
    CalibrationOptions co;
    co.robust_scale = 0.02 / kMetresPerUnit;
    co.guess_sigma = guess_sigma_m / kMetresPerUnit;  // animkit solve's defaults (--placement-prior, --refine-prior)
    co.marker_sigma = 0.005 / kMetresPerUnit;
    co.first_frame = range.first;
    co.last_frame = range.second;
    co.joints = joints;
    co.refine_known = known_sigma_m > 0;
    co.known_sigma = known_sigma_m / kMetresPerUnit;
    co.bone_scales = bone_scales;
    Calibration cal = mocap::calibrate(sk, set0, columns, m, co);
    set = std::move(cal.set);
    sk = std::move(cal.skeleton);
    if (scales) *scales = cal.bone_scales;
  }
  TrackerOptions to;
  to.robust_scale = 0.02 / kMetresPerUnit;
  to.joints = joints;
  Tracker tracker(sk, set, columns, to);
  TakeResult r = track_take(tracker, m);
  if (smooth) {
    SmootherReport sr;
    SmootherOptions so = SmootherOptions::for_units(kMetresPerUnit);
    so.threads = 0;  // as animkit solve --smooth: every core
    smooth_take(tracker, m, r, so, &sr);
    std::printf("smoothed: %d windows in %.1f s\n", sr.windows, sr.seconds);
  }
  const int nf = m.frame_count();
  const Eigen::MatrixXd ours = joint_positions_of(sk, r.clip, nf, m.rate);
  const Eigen::Isometry3d T = heading_alignment(ours, c.theirs, c.joints);
  if (alignment) *alignment = T;
  CmuSolve out;
  const int judged = nf - judge_from;
  for (int f = judge_from; f < nf; ++f) {
    double e = 0;
    for (int j : c.joints)
      e += (T * Eigen::Vector3d(ours.block<1, 3>(f, 3 * j).transpose()) - c.theirs.block<1, 3>(f, 3 * j).transpose())
               .norm();
    e = e / c.joints.size() * kMetresPerUnit;
    out.mean_joint_m += e / judged;
    out.worst_frame_m = std::max(out.worst_frame_m, e);
    out.frames_rms_under_2cm += (r.frames[f].rms_error * kMetresPerUnit < 0.02) / double(judged);
    out.frames_max_under_4cm += (r.frames[f].max_error * kMetresPerUnit < 0.04) / double(judged);
  }
  std::vector<double> rms;
  for (int f = judge_from; f < nf; ++f) rms.push_back(r.frames[f].rms_error * kMetresPerUnit);
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  out.median_rms_m = rms[rms.size() / 2];
  out.heading_deg = Eigen::AngleAxisd(T.linear()).angle() * 180 / M_PI;
  std::printf(
      "CMU 01_01, %s: joint distance to CMU's solution %.1f mm mean, %.1f mm worst frame (frames %d-%d); marker RMS "
      "< 2 cm on %.1f%% of them (median %.1f mm), max < 4 cm on %.1f%%; heading %.1f deg\n",
      label.c_str(), 1e3 * out.mean_joint_m, 1e3 * out.worst_frame_m, judge_from, nf - 1,
      100 * out.frames_rms_under_2cm, 1e3 * out.median_rms_m, 100 * out.frames_max_under_4cm, out.heading_deg);
  return out;
}

MarkerSet load_set(const std::string& name) {
  return load_marker_set(test::source_path("data/markersets/" + name), cmu().scene.skeleton);
}

// Names and joints only (data/markersets/cmu41_uncalibrated.json: no offsets, no template),
// calibrated on the take's first half and judged on the second, which the calibration never
// saw. The functional joint centres and the markers' clouds about their bones hold the
// skeleton: 64.3 mm mean from CMU's solution (measured 2026-12-18; 81.7 mm without the
// centres, 114.6 mm before either), median marker RMS 2.8 mm. Issue 16 asks for < 30 mm: not
// met. Much of what is left is the model: CMU's solution keeps the hip links and clavicles
// still and turns knees and elbows as hinges, where this skeleton has a ball joint each.
TEST(CmuReal, NamesOnlySetCalibratedOnTheTake) {
  const CmuSolve s =
      solve(load_set("cmu41_uncalibrated.json"), true, 1376, "names only, calibrated on frames 0-1375", nullptr, 0.01,
            0, false, nullptr, false, nullptr, {0, 1375});
  EXPECT_NEAR(s.heading_deg, 90.0, 1.0);  // the manifest's axis map
  EXPECT_LT(s.mean_joint_m, 0.066);
  EXPECT_LT(s.median_rms_m, 0.020);
  EXPECT_GT(s.frames_rms_under_2cm, 0.95);
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * s.mean_joint_m));
}

// The names-only set on CMU's own skeleton (01.asf, its bones' dof kept: hinge knees and
// elbows, still hip links), against CMU's own solution (01_01.amc): calibrated on the first
// half, judged on the second. Measured 2026-12-18: 42.6 mm mean (the same set on the BVH: 64.3
// mm, whose upper body the cgspeed conversion shortened; with ball joints everywhere on the ASF
// 45.6 mm). Issue 16 asks for < 30 mm: not met. What is left lies along the knees' and elbows'
// axes: the calibrated joints sit at the lateral markers (LKNE, LANK, LELB), 4-6 cm from where
// CMU's anatomical model puts them, which the motion of a hinge cannot tell.
TEST(CmuReal, NamesOnlySetOnCmusOwnSkeleton) {
  const Cmu& a = cmu_asf();
  const MarkerSet set = load_marker_set(test::source_path("data/markersets/cmu41_asf_names.json"), a.scene.skeleton);
  const std::vector<JointFreedom> joints =
      asf_joint_freedoms(load_asf(test::shared_path("data/markers/cmu_01_01/01.asf")), a.scene.skeleton);
  const CmuSolve s = solve(set, true, 1376, "ASF, names only, calibrated on frames 0-1375", nullptr, 0.01, 0, false,
                           &a.scene.skeleton, false, nullptr, {0, 1375}, a, joints);
  EXPECT_LT(s.mean_joint_m, 0.045);
  EXPECT_LT(s.median_rms_m, 0.020);
  EXPECT_GT(s.frames_max_under_4cm, 0.99);
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * s.mean_joint_m));
}

// The solve on the ASF's dof reproduces CMU's own solution when it has CMU's placement: the
// offsets fitted to the AMC's motion on the first half (fit_offsets_to_motion, in the markers'
// world by the heading alignment of the names-only solve) give 14.6 mm on the second
// (measured 2026-12-18): the hinges and still joints hold what the AMC does.
TEST(CmuReal, AsfDofFollowCmusSolutionWithItsOffsets) {
  const Cmu& a = cmu_asf();
  const MarkerSet names = load_marker_set(test::source_path("data/markersets/cmu41_asf_names.json"), a.scene.skeleton);
  const std::vector<JointFreedom> joints =
      asf_joint_freedoms(load_asf(test::shared_path("data/markers/cmu_01_01/01.asf")), a.scene.skeleton);
  Eigen::Isometry3d markers_to_cmu;
  solve(names, true, 1376, "ASF, names only (for the alignment)", &markers_to_cmu, 0.01, 0, false, &a.scene.skeleton,
        false, nullptr, {0, 1375}, a, joints);
  const std::vector<int> columns = bind_markers(names, a.markers, "01_01.c3d");
  const MarkerSet fitted = fit_offsets_to_motion(a.scene.skeleton, names, columns, a.markers, a.solution, 120, 0, 1375,
                                                 markers_to_cmu.inverse());
  const CmuSolve s = solve(fitted, false, 1376, "ASF, offsets fitted to the AMC on frames 0-1375", nullptr, 0.01, 0,
                           false, &a.scene.skeleton, false, nullptr, {0, 1375}, a, joints);
  EXPECT_LT(s.mean_joint_m, 0.018);
  EXPECT_LT(s.worst_frame_m, 0.045);
}

// With the anatomical placement template (data/markersets/cmu41_template.json) the skeleton
// sits where CMU's does to 44 mm mean (77 mm worst frame), half the distance without it. Issue
// 5 asks for < 30 mm: not met from the markers alone; this guards the figure.
TEST(CmuReal, PlacementTemplateHalvesTheDistanceToCmusSolution) {
  const CmuSolve s = solve(load_set("cmu41_template.json"), true, 0, "placement template");
  EXPECT_LT(s.mean_joint_m, 0.050);
  EXPECT_LT(s.worst_frame_m, 0.100);
  EXPECT_GT(s.frames_rms_under_2cm, 0.90);
  EXPECT_GT(s.frames_max_under_4cm, 0.80);
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * s.mean_joint_m));
}

// The subject calibration: offsets fitted to CMU's solution on the first 2 s only (as a
// subject's calibration trial fixes them for a session), shipped as cmu41_subject01.json; the
// per-frame solve with them then follows CMU's solution on the other 21 s to under 3 cm. CMU's
// world is placed in the markers' by the heading alignment of the template solve (a turn of
// 90° about +Y, the manifest's axis map C3D (X, Y, Z) ↔ AMC (Z, X, Y), and a shift).
TEST(CmuReal, SubjectCalibratedSetAgreesWithCmusSolution) {
  const Cmu& c = cmu();
  const MarkerSet templ = load_set("cmu41_template.json");
  Eigen::Isometry3d markers_to_cmu;
  solve(templ, true, 0, "placement template (for the alignment)", &markers_to_cmu);
  const std::vector<int> columns = bind_markers(templ, c.markers, "01_01.c3d");
  const MarkerSet fitted =
      fit_offsets_to_motion(c.scene.skeleton, templ, columns, c.markers, c.solution,
                            1.0 / c.scene.clips[0].sample_period, 0, kCalibrationLast, markers_to_cmu.inverse());
  const std::string shipped = test::source_path("data/markersets/cmu41_subject01.json");
  if (const char* u = std::getenv("ANIMKIT_UPDATE_MARKERSETS"); u && std::string(u) == "1") {
    write_file_atomic(shipped, [&](std::ostream& out) { out << format_marker_set(fitted); });
    GTEST_SKIP() << "wrote " << shipped;
  }
  // The shipped file is what this procedure gives, to 1 mm: the heading alignment comes from
  // the template solve, whose Ceres calibration ends within tenths of a millimetre of where it
  // ended when the file was written (its convergence follows the solver's arithmetic: the
  // analytic marker Jacobians moved every offset by 0.6 mm).
  const MarkerSet set = load_set("cmu41_subject01.json");
  ASSERT_EQ(set.markers.size(), fitted.markers.size());
  for (size_t i = 0; i < set.markers.size(); ++i) {
    ASSERT_TRUE(set.markers[i].offset) << set.markers[i].name;
    EXPECT_LT((*set.markers[i].offset - *fitted.markers[i].offset).norm() * kMetresPerUnit, 1e-3)
        << set.markers[i].name;
  }
  const CmuSolve s = solve(set, false, kCalibrationLast + 1, "subject-calibrated offsets");
  EXPECT_LT(s.mean_joint_m, 0.030);  // issue 5
  EXPECT_LT(s.worst_frame_m, 0.080);
  EXPECT_GT(s.frames_rms_under_2cm, 0.90);
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * s.mean_joint_m));
}

// The subject calibration refined on this session's first 2 s (animkit solve --calibrate 0:239
// with a marker set that gives offsets: each offset pulled back to the subject's with
// --refine-prior, 4 mm): the markers are fitted as biomechanics practice asks (RMS under 2 cm on
// 99.7% of the judged frames; max under 4 cm on 90.1%) while the skeleton stays within 3 cm of
// CMU's (28.4 mm mean, 63.8 mm worst frame; measured 2026-12-16 with the analytic marker
// Jacobians, 28.5 mm / 100% / 90.6% with automatic differentiation). The trade is monotone in the prior:
// 3 mm gives 27.0 mm / 99.6% / 89.0%, 6 mm 31.5 mm / 100% / 94.3%. CMU's own solution, with the
// subject offsets, does not fit the markers to those tolerances: its skeleton's rigid segments
// do not follow the skin markers that closely.
TEST(CmuReal, SubjectSetRefinedOnTheTakeFitsTheMarkersAndStaysNearCmusSolution) {
  const CmuSolve s = solve(load_set("cmu41_subject01.json"), true, kCalibrationLast + 1,
                           "subject offsets refined on frames 0-239", nullptr, 0.01, 0.004);
  EXPECT_LT(s.mean_joint_m, 0.030);
  EXPECT_LT(s.worst_frame_m, 0.080);
  EXPECT_GT(s.frames_rms_under_2cm, 0.99);
  EXPECT_GT(s.frames_max_under_4cm, 0.85);
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * s.mean_joint_m));
}

// The refined subject set with segment scales on CMU's own skeleton (animkit solve --calibrate
// 0:239 --bone-scales): the scales let the rigid segments follow the skin markers more closely
// (measured 2026-12-16: max marker error under 4 cm on 95.3% of the judged frames, 90.6% without;
// RMS under 2 cm on 100%) while the skeleton stays within 3 cm of CMU's (29.0 mm).
TEST(CmuReal, SubjectSetRefinedWithBoneScalesFitsEveryFrameCloser) {
  std::vector<double> scales;
  const CmuSolve s =
      solve(load_set("cmu41_subject01.json"), true, kCalibrationLast + 1, "subject offsets refined, segment scales",
            nullptr, 0.01, 0.004, false, nullptr, true, &scales);
  EXPECT_LT(s.mean_joint_m, 0.030);
  EXPECT_GT(s.frames_rms_under_2cm, 0.99);
  EXPECT_GT(s.frames_max_under_4cm, 0.93);
  for (double k : scales) {
    EXPECT_GT(k, 0.8);
    EXPECT_LT(k, 1.25);
  }
  RecordProperty("frames_max_under_4cm", std::to_string(s.frames_max_under_4cm));
}

// The batch solve (animkit solve --smooth) after the template calibration: full Levenberg–
// Marquardt over 120-frame windows finds the fits the warm-started per-frame solve (3 iterations
// a frame) misses: marker RMS under 2 cm on 100% of frames (92.9% per-frame), max under 4 cm on
// 92.9% (81.8%), 43.4 mm from CMU's solution (44.0); 16 s for the 2751 frames on 2 threads
// (measured 2026-12-16). With the refined subject set it gives 28.3 mm, 100%, 89.8%.
// A skeleton of the wrong size: CMU's skeleton shrunk to 90% (every segment) with the subject's
// marker placement shrunk with it (as a generic model's markers are placed for its size).
// Calibrating the segments' scales on the first 2 s of the real markers brings the legs and
// arms back to the subject's size and the motion back to CMU's solution; the offsets alone
// (here given, so unchanged) cannot. Measured 2026-12-16: thighs and shins within 1.3% of the
// subject's, upper arms and forearms within 4.8%; 25.6 mm from CMU's solution (77.2 mm
// unscaled), marker RMS under 2 cm on 100% of the judged frames (0%), max under 4 cm on 84.1%.
// With the offsets calibrated too (from the template) 2 s of hops cannot tell a segment's size
// from its markers' depth: the scales overshoot (1.15–1.49 for 1.11).
TEST(CmuReal, BoneScalesRestoreTheSubjectFromASmallerSkeleton) {
  const Skeleton& sk = cmu().scene.skeleton;
  const Skeleton small = scale_bones(sk, std::vector<double>(sk.size(), 0.9));
  MarkerSet set = load_set("cmu41_subject01.json");
  for (MarkerSpec& m : set.markers) *m.offset *= 0.9;
  const CmuSolve unscaled = solve(set, false, kCalibrationLast + 1, "90% skeleton", nullptr, 0.01, 0, false, &small);
  std::vector<double> scales;
  const CmuSolve scaled = solve(set, true, kCalibrationLast + 1, "90% skeleton, bone scales", nullptr, 0.01, 0, false,
                                &small, true, &scales);
  double leg_error = 0, arm_error = 0;
  std::string limbs;
  for (const char* name :
       {"LeftUpLeg", "RightUpLeg", "LeftLeg", "RightLeg", "LeftArm", "RightArm", "LeftForeArm", "RightForeArm"}) {
    const double k = scales[sk.find(name)];
    limbs += std::string(" ") + name + " " + std::to_string(k);
    double& e = std::string(name).find("Arm") != std::string::npos ? arm_error : leg_error;
    e = std::max(e, std::abs(k * 0.9 - 1));
  }
  std::printf("segment scales (subject: 1.111):%s; worst size error legs %.1f%%, arms %.1f%%\n", limbs.c_str(),
              100 * leg_error, 100 * arm_error);
  EXPECT_LT(leg_error, 0.02);
  EXPECT_LT(arm_error, 0.06);
  EXPECT_LT(scaled.mean_joint_m, 0.030);
  EXPECT_LT(scaled.mean_joint_m, 0.5 * unscaled.mean_joint_m);
  EXPECT_GT(scaled.frames_rms_under_2cm, unscaled.frames_rms_under_2cm);
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * scaled.mean_joint_m));
}

TEST(CmuReal, BatchSolveFitsTheMarkersBetterThanThePerFrameSolve) {
  const CmuSolve s =
      solve(load_set("cmu41_template.json"), true, 0, "placement template, batch solve", nullptr, 0.01, 0, true);
  EXPECT_LT(s.mean_joint_m, 0.046);
  EXPECT_GT(s.frames_rms_under_2cm, 0.99);
  EXPECT_GT(s.frames_max_under_4cm, 0.90);
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * s.mean_joint_m));
}

}  // namespace
}  // namespace animkit::mocap
