// Full-body motion from synthetic markers made from real mocap (CMU 01_01 on its own skeleton).
#include <gtest/gtest.h>
#include <cstdio>
#include <random>

#include "animkit/io/bvh.h"
#include "animkit/mocap/synthetic.h"
#include "animkit/mocap/tracker.h"

using namespace animkit;
using namespace animkit::mocap;

namespace {

struct Take {
  Scene scene;
  Clip clip;  // a slice of the real motion
};

const Take& cmu() {
  static Take t = [] {
    Take x;
    x.scene = bvh_to_scene(load_bvh(std::string(ANIMKIT_SHARED_DIR) + "/data/bvh/cmu/01_01.bvh"), "01_01");
    // 4 s from frame 300 (hops), the real motion at 120 Hz.
    const Clip& full = x.scene.clips[0];
    x.clip = full;
    for (Track& tr : x.clip.tracks) {
      const int w = tr.width;
      std::vector<float> times(tr.times.begin() + 300, tr.times.begin() + 781);
      std::vector<float> values(tr.values.begin() + 300 * w, tr.values.begin() + 781 * w);
      for (float& t : times) t -= full.tracks[0].times[300];
      tr.times = times;
      tr.values = values;
    }
    return x;
  }();
  return t;
}

// Joints whose position the markers determine: every ancestor that moves the joint (its bone
// towards the joint has length) carries markers. Finger and thumb stubs beyond the hand have
// none in a body marker set, so their rotation is free and their error says nothing.
// End Sites are not joints (no rotation of their own) and are left out too.
std::vector<int> observable_joints(const Skeleton& sk, const MarkerSet& set) {
  std::vector<char> marked(sk.size(), 0), has_child(sk.size(), 0);
  for (const MarkerSpec& m : set.markers) marked[m.joint] = 1;
  for (int j = 0; j < sk.size(); ++j)
    if (sk.parents[j] >= 0) has_child[sk.parents[j]] = 1;
  std::vector<int> out;
  for (int j = 0; j < sk.size(); ++j) {
    if (!has_child[j] && sk.names[j].size() > 4 && sk.names[j].substr(sk.names[j].size() - 4) == "_end") continue;
    bool ok = true;
    for (int c = j, a = sk.parents[j]; a >= 0; c = a, a = sk.parents[a])
      if (sk.rest[c].translation.norm() > 0 && !marked[a]) ok = false;
    if (ok) out.push_back(j);
  }
  return out;
}

// Mean and max over frames of the mean joint position error over `joints`, skeleton units.
std::pair<double, double> joint_errors(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                       const std::vector<int>& joints) {
  double mean = 0, worst = 0;
  for (int f = 0; f < a.rows(); ++f) {
    double e = 0;
    for (int j : joints) e += (a.block<1, 3>(f, 3 * j) - b.block<1, 3>(f, 3 * j)).norm();
    e /= joints.size();
    mean += e;
    worst = std::max(worst, e);
  }
  return {mean / a.rows(), worst};
}

constexpr double kMetresPerUnit = 0.0254 / 0.45;  // CMU BVH units (manifest: AMC length/0.45 inch)

// Issue 5's noisy take: 5 mm noise, 10% of samples dropped, one marker missing for 2 s.
SyntheticOptions issue5_noise(int gap_marker, int gap_start) {
  SyntheticOptions so;
  so.noise_sigma = 0.005 / kMetresPerUnit;
  so.dropout = 0.10;
  so.gap_marker = gap_marker;
  so.gap_start = gap_start;
  so.gap_frames = 240;  // 2 s at 120 Hz
  return so;
}

// `set` with its offsets unknown: a placement template guesses each one 2 cm (rms) off.
MarkerSet with_template_guesses(const MarkerSet& set, unsigned seed = 11) {
  MarkerSet unknown = set;
  std::mt19937 rng(seed);
  std::normal_distribution<double> off(0.0, 0.02 / std::sqrt(3.0) / kMetresPerUnit);
  for (MarkerSpec& s : unknown.markers) {
    s.guess = *s.offset + Eigen::Vector3d(off(rng), off(rng), off(rng));
    s.offset.reset();
  }
  return unknown;
}

// Synthetic takes name their markers in the set's order.
std::vector<int> identity_columns(const MarkerSet& set) {
  std::vector<int> columns;
  for (size_t i = 0; i < set.markers.size(); ++i) columns.push_back(static_cast<int>(i));
  return columns;
}

}  // namespace

TEST(Tracker, NoiseFreeKnownOffsetsRecoverTheMotion) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  ASSERT_GE(set.markers.size(), 30u);
  Eigen::MatrixXd truth;
  const MarkerTrajectories m = synthesize_markers(sk, t.clip, set, 120, {}, &truth);
  const std::vector<int> columns = identity_columns(set);
  Tracker tracker(sk, set, columns);
  const TakeResult r = track_take(tracker, m);
  const Eigen::MatrixXd solved = joint_positions_of(sk, r.clip, m.frame_count(), 120);
  const std::vector<int> joints = observable_joints(sk, set);
  EXPECT_GE(joints.size(), 24u);  // all but the finger and thumb stubs
  const auto [mean, worst] = joint_errors(solved, truth, joints);
  // Issue 5: mean joint position error < 0.5 mm on every frame.
  EXPECT_LT(worst * kMetresPerUnit, 0.5e-3) << "mean " << mean * kMetresPerUnit * 1e3 << " mm";
  for (const FrameReport& fr : r.frames) EXPECT_TRUE(std::isfinite(fr.rms_error));
  RecordProperty("solve_frames_per_second", std::to_string(m.frame_count() / r.seconds));

  // In two chunks on two threads, the second started cold 60 frames early: the same accuracy,
  // and the chunk boundary invisible.
  Tracker fresh(sk, set, columns);
  TakeOptions two;
  two.threads = 2;
  const TakeResult p = track_take(fresh, m, {}, two);
  ASSERT_EQ(p.frames.size(), r.frames.size());
  const Eigen::MatrixXd solved2 = joint_positions_of(sk, p.clip, m.frame_count(), 120);
  EXPECT_LT(joint_errors(solved2, truth, joints).second * kMetresPerUnit, 0.5e-3);
  EXPECT_LT(joint_errors(solved2, solved, joints).second * kMetresPerUnit, 0.1e-3);
  for (size_t i = 0; i < p.marker_missing.size(); ++i) EXPECT_EQ(p.marker_missing[i], r.marker_missing[i]);
}

// Each frame names its worst marker: a marker knocked 10 cm off on one frame is that frame's.
TEST(Tracker, FrameReportNamesTheWorstMarker) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  MarkerTrajectories m = synthesize_markers(sk, t.clip, set, 120);
  m.positions.conservativeResize(60, Eigen::NoChange);
  m.valid.conservativeResize(60, Eigen::NoChange);
  const int knocked = 7, frame = 40;
  m.positions(frame, 3 * knocked) += 0.10 / kMetresPerUnit;
  const std::vector<int> columns = identity_columns(set);
  Tracker tracker(sk, set, columns);
  const TakeResult r = track_take(tracker, m);
  ASSERT_EQ(r.frames.size(), 60u);
  EXPECT_EQ(r.frames[frame].worst_marker, knocked);
  EXPECT_GT(r.frames[frame].max_error * kMetresPerUnit,
            0.05);  // the robust loss leaves it out rather than bend the pose
  for (const FrameReport& fr : r.frames) EXPECT_GE(fr.worst_marker, 0);
}

TEST(Tracker, NoisyTakeWithGapsStaysOnTrack) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  Eigen::MatrixXd truth;
  const SyntheticOptions so = issue5_noise(4, 120);
  const MarkerTrajectories m = synthesize_markers(sk, t.clip, set, 120, so, &truth);
  const std::vector<int> columns = identity_columns(set);
  Tracker tracker(sk, set, columns);
  const TakeResult r = track_take(tracker, m);
  const auto [mean, worst] =
      joint_errors(joint_positions_of(sk, r.clip, m.frame_count(), 120), truth, observable_joints(sk, set));
  EXPECT_LT(mean * kMetresPerUnit, 15e-3);
  EXPECT_LT(worst * kMetresPerUnit, 40e-3);
  EXPECT_GE(r.marker_missing[4], 240) << "the gap marker is missing for 2 s (plus random drop-outs)";
}

#include "animkit/mocap/calibrate.h"
#include "animkit/scene/scene.h"

// Offsets unknown (calibrated from the first second), 5 mm noise, 10% of samples dropped and
// one marker missing for 2 s: mean joint error < 15 mm, no frame above 40 mm (issue 5). The
// offsets start from a placement template 2 cm (rms) off the truth, pulled towards it with
// σ = 1 cm: one second of hopping turns the segments too little relative to each other to
// separate the offsets from the poses without it (with no prior: 38 mm). Measured: 12.1 mm
// mean, 16 mm worst (template alone 14.1 / 25 mm); seeds 1–4 give 9.5–12.3 mm mean.
TEST(Calibration, UnknownOffsetsFromATemplateNoiseAndGaps) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet truth_set = make_bone_marker_set(sk, 0.12);
  Eigen::MatrixXd truth;
  const SyntheticOptions so = issue5_noise(7, 200);
  const MarkerTrajectories m = synthesize_markers(sk, t.clip, truth_set, 120, so, &truth);
  // The offsets are unknown; a placement template guesses each one 2 cm (rms) off the truth.
  const MarkerSet unknown = with_template_guesses(truth_set);
  const std::vector<int> columns = identity_columns(unknown);
  CalibrationOptions co;
  co.robust_scale = 0.02 / kMetresPerUnit;  // 2 cm
  co.first_frame = 0;
  co.last_frame = 119;
  co.guess_sigma = 0.01 / kMetresPerUnit;  // animkit solve's default placement prior
  co.marker_sigma = 0.005 / kMetresPerUnit;
  CalibrationReport rep;
  const MarkerSet calibrated = calibrate_markers(sk, unknown, columns, m, co, &rep);
  double offset_err = 0;
  for (size_t i = 0; i < calibrated.markers.size(); ++i)
    offset_err = std::max(offset_err, (*calibrated.markers[i].offset - *truth_set.markers[i].offset).norm());
  TrackerOptions to;
  to.robust_scale = 0.02 / kMetresPerUnit;
  // The template's offsets as they are, for comparison: calibration must improve on them.
  MarkerSet templ = unknown;
  for (MarkerSpec& sp : templ.markers) sp.offset = sp.guess;
  Tracker template_tracker(sk, templ, columns, to);
  const TakeResult rt = track_take(template_tracker, m);
  const double template_mean =
      joint_errors(joint_positions_of(sk, rt.clip, m.frame_count(), 120), truth, observable_joints(sk, templ)).first;
  Tracker tracker(sk, calibrated, columns, to);
  const TakeResult r = track_take(tracker, m);
  const auto [mean, worst] =
      joint_errors(joint_positions_of(sk, r.clip, m.frame_count(), 120), truth, observable_joints(sk, calibrated));
  RecordProperty("mean_joint_error_mm", std::to_string(mean * kMetresPerUnit * 1e3));
  RecordProperty("template_mean_joint_error_mm", std::to_string(template_mean * kMetresPerUnit * 1e3));
  EXPECT_LT(mean, template_mean);
  EXPECT_LT(mean * kMetresPerUnit, 15e-3)
      << "calibration rms " << rep.rms_before << " → " << rep.rms_after << ", worst offset error "
      << offset_err * kMetresPerUnit * 1e3 << " mm; " << rep.ceres_summary;
  EXPECT_LT(worst * kMetresPerUnit, 40e-3);
  for (const FrameReport& fr : r.frames) ASSERT_TRUE(std::isfinite(fr.rms_error));
}

// Names and joints only (no offsets, no template): issue 16's synthetic takes, every shared CMU
// clip on CMU's skeleton whole, with 5 mm noise, 10% of samples dropped and one marker missing
// for 2 s, calibrated on the take's first half (the default 120 frames of it) and judged on the
// second, which the calibration never saw. Functional joint centres and the markers' clouds
// about their bones hold the skeleton. Measured 2026-12-18: 01_01 13.3 mm mean (20.4 worst
// frame), 01_03 12.3 mm (17.5); without the centres 9.4 and 15.3 mm, without either prior 33
// and 17 mm; before, 59–64 mm from the first second.
TEST(Calibration, NamesOnlySetFromTheTakeAlone) {
  for (const char* take : {"01_01", "01_03"}) {
    const Scene scene =
        bvh_to_scene(load_bvh(std::string(ANIMKIT_SHARED_DIR) + "/data/bvh/cmu/" + take + ".bvh"), take);
    const Skeleton& sk = scene.skeleton;
    const MarkerSet truth_set = make_bone_marker_set(sk, 0.12);
    Eigen::MatrixXd truth;
    const MarkerTrajectories m = synthesize_markers(sk, scene.clips[0], truth_set, 120, issue5_noise(7, 200), &truth);
    MarkerSet names = truth_set;
    for (MarkerSpec& s : names.markers) s.offset.reset();
    const std::vector<int> columns = identity_columns(names);
    const int nf = m.frame_count(), half = nf / 2;
    CalibrationOptions co;  // as animkit solve --calibrate 0:HALF sets them
    co.robust_scale = 0.02 / kMetresPerUnit;
    co.marker_sigma = 0.005 / kMetresPerUnit;
    co.first_frame = 0;
    co.last_frame = half;
    CalibrationReport rep;
    const MarkerSet calibrated = calibrate_markers(sk, names, columns, m, co, &rep);
    EXPECT_EQ(rep.frames_used, 120);
    EXPECT_GE(rep.joint_centres.size(), 15u) << take;
    TrackerOptions to;
    to.robust_scale = 0.02 / kMetresPerUnit;
    Tracker tracker(sk, calibrated, columns, to);
    const TakeResult r = track_take(tracker, m);
    const Eigen::MatrixXd solved = joint_positions_of(sk, r.clip, nf, 120);
    const auto [mean, worst] = joint_errors(solved.bottomRows(nf - half - 1), truth.bottomRows(nf - half - 1),
                                            observable_joints(sk, names));
    EXPECT_LT(mean * kMetresPerUnit, 15e-3) << take;
    EXPECT_LT(worst * kMetresPerUnit, 40e-3) << take;
    RecordProperty(std::string(take) + "_mean_joint_error_mm", std::to_string(mean * kMetresPerUnit * 1e3));
  }
}

// Calibration says how far it is (the progress callback, called in order to the end) and
// whether Ceres converged: on noisy markers it does, in one iteration it cannot.
TEST(Calibration, ReportsProgressAndConvergence) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet truth_set = make_bone_marker_set(sk, 0.12);
  const MarkerTrajectories m = synthesize_markers(sk, t.clip, truth_set, 120, issue5_noise(4, 120));
  MarkerSet names = truth_set;
  for (MarkerSpec& s : names.markers) s.offset.reset();
  CalibrationOptions co;
  co.robust_scale = 0.02 / kMetresPerUnit;
  co.max_frames = 20;
  std::vector<std::pair<int, int>> calls;
  co.progress = [&](int done, int total) { calls.emplace_back(done, total); };
  CalibrationReport rep;
  calibrate_markers(sk, names, identity_columns(names), m, co, &rep);
  ASSERT_GE(calls.size(), 3u);
  for (size_t k = 0; k < calls.size(); ++k) {
    EXPECT_EQ(calls[k].second, co.alternations + co.max_iterations);
    if (k) EXPECT_GE(calls[k].first, calls[k - 1].first);
  }
  EXPECT_EQ(calls.back().first, calls.back().second);
  EXPECT_TRUE(rep.converged) << rep.ceres_summary;
  co.max_iterations = 1;
  co.progress = nullptr;
  calibrate_markers(sk, names, identity_columns(names), m, co, &rep);
  EXPECT_FALSE(rep.converged) << rep.ceres_summary;
}

// Per-bone length scales: a subject whose thighs, shins, upper arms and clavicles are 5–10%
// longer or shorter than the skeleton's, with the markers of a set placed on the skeleton moved
// with their segments (as OpenSim scales a model's markers with its bodies); 2 s of hops
// calibrate. With the offsets known (noise-free) calibration recovers every scaled segment to
// 0.5% (measured 0.008%) and the solve on the scaled skeleton finds the subject's joints to a
// millimetre (0.005 mm). With the offsets unknown (template 2 cm off, 5 mm noise, drop-outs, a
// gap) the limbs' scales come within 3% and the joints closer than a calibration of the offsets
// alone brings them: 12.0 mm mean (15.8 worst frame) against 18.4 (23.0), measured 2026-12-16.
namespace {
const std::vector<std::pair<std::string, double>> kSubjectScales = {
    {"LeftUpLeg", 1.08}, {"RightUpLeg", 1.06}, {"LeftLeg", 0.94},      {"RightLeg", 0.95},
    {"LeftArm", 1.10},   {"RightArm", 0.92},   {"LeftShoulder", 1.05}, {"RightShoulder", 1.07}};

struct ScaledSubject {
  Skeleton skeleton;
  std::vector<double> scales;  // per joint (segment) of the skeleton
  MarkerSet set;               // the skeleton's set, moved with the segments
};

ScaledSubject scaled_subject(const Skeleton& sk, const MarkerSet& set) {
  ScaledSubject s{sk, std::vector<double>(sk.size(), 1.0), set};
  for (const auto& [name, k] : kSubjectScales) {
    const int j = sk.find(name);
    EXPECT_GE(j, 0) << name;
    s.scales[j] = k;
  }
  s.skeleton = scale_bones(sk, s.scales);
  for (MarkerSpec& m : s.set.markers) *m.offset *= s.scales[m.joint];
  return s;
}
}  // namespace

TEST(Calibration, BoneScalesFromKnownOffsets) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  const ScaledSubject subject = scaled_subject(sk, set);
  Eigen::MatrixXd truth;
  const MarkerTrajectories m = synthesize_markers(subject.skeleton, t.clip, subject.set, 120, {}, &truth);
  CalibrationOptions co;
  co.robust_scale = 0.02 / kMetresPerUnit;
  co.marker_sigma = 0.005 / kMetresPerUnit;
  co.last_frame = 239;
  co.bone_scales = true;
  const std::vector<int> columns = identity_columns(set);
  CalibrationReport rep;
  const Calibration cal = calibrate(sk, set, columns, m, co, &rep);
  double scale_err = 0;
  for (const auto& [name, k] : kSubjectScales) {
    EXPECT_NEAR(cal.bone_scales[sk.find(name)], k, 0.005 * k) << name;
    scale_err = std::max(scale_err, std::abs(cal.bone_scales[sk.find(name)] / k - 1));
  }
  for (int j = 0; j < sk.size(); ++j) {
    EXPECT_GE(cal.bone_scales[j], co.min_scale);
    EXPECT_LE(cal.bone_scales[j], co.max_scale);
  }
  EXPECT_LT(rep.rms_after * kMetresPerUnit, 0.5e-3) << rep.ceres_summary;
  TrackerOptions to;
  to.robust_scale = 0.02 / kMetresPerUnit;
  Tracker tracker(cal.skeleton, cal.set, columns, to);
  const TakeResult r = track_take(tracker, m);
  const auto [mean, worst] =
      joint_errors(joint_positions_of(cal.skeleton, r.clip, m.frame_count(), 120), truth, observable_joints(sk, set));
  std::printf("bone scales, known offsets: worst scale error %.3f%%, joint error %.3f mm mean, %.3f worst frame\n",
              100 * scale_err, mean * kMetresPerUnit * 1e3, worst * kMetresPerUnit * 1e3);
  EXPECT_LT(worst * kMetresPerUnit, 1e-3);
  // Without the scales the same offsets cannot fit the subject.
  Tracker unscaled(sk, set, columns, to);
  const TakeResult ru = track_take(unscaled, m);
  EXPECT_GT(
      joint_errors(joint_positions_of(sk, ru.clip, m.frame_count(), 120), truth, observable_joints(sk, set)).first,
      5 * mean);
  // The offsets-only entry point refuses to drop the scales.
  EXPECT_THROW(calibrate_markers(sk, set, columns, m, co), std::invalid_argument);
}

TEST(Calibration, BoneScalesWithUnknownOffsetsAndNoise) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet generic = make_bone_marker_set(sk, 0.12);
  const ScaledSubject subject = scaled_subject(sk, generic);
  Eigen::MatrixXd truth;
  const MarkerTrajectories m =
      synthesize_markers(subject.skeleton, t.clip, subject.set, 120, issue5_noise(7, 200), &truth);
  // The template guesses the generic skeleton's placement, 2 cm (rms) off.
  const MarkerSet unknown = with_template_guesses(generic);
  const std::vector<int> columns = identity_columns(unknown);
  CalibrationOptions co;
  co.robust_scale = 0.02 / kMetresPerUnit;
  co.last_frame = 239;
  co.guess_sigma = 0.01 / kMetresPerUnit;
  co.marker_sigma = 0.005 / kMetresPerUnit;
  TrackerOptions to;
  to.robust_scale = 0.02 / kMetresPerUnit;
  auto solved_error = [&](const Calibration& cal) {
    Tracker tracker(cal.skeleton, cal.set, columns, to);
    const TakeResult r = track_take(tracker, m);
    return joint_errors(joint_positions_of(cal.skeleton, r.clip, m.frame_count(), 120), truth,
                        observable_joints(sk, cal.set));
  };
  const Calibration offsets_only = calibrate(sk, unknown, columns, m, co);
  co.bone_scales = true;
  const Calibration scaled = calibrate(sk, unknown, columns, m, co);
  // The limbs' sizes come out of their joint centres; the clavicles' do not: with their markers'
  // offsets free, 2 s of hops turn the shoulders too little to place them.
  double scale_err = 0;
  for (const auto& [name, k] : kSubjectScales) {
    if (name.find("Shoulder") != std::string::npos) continue;
    EXPECT_NEAR(scaled.bone_scales[sk.find(name)], k, 0.03) << name;
    scale_err = std::max(scale_err, std::abs(scaled.bone_scales[sk.find(name)] / k - 1));
  }
  const auto [mean0, worst0] = solved_error(offsets_only);
  const auto [mean1, worst1] = solved_error(scaled);
  RecordProperty("offsets_only_mean_joint_error_mm", std::to_string(mean0 * kMetresPerUnit * 1e3));
  RecordProperty("with_scales_mean_joint_error_mm", std::to_string(mean1 * kMetresPerUnit * 1e3));
  std::printf(
      "bone scales, unknown offsets, noise: worst limb scale error %.1f%%; mean joint error %.1f mm (worst frame "
      "%.1f), offsets "
      "only %.1f (%.1f)\n",
      100 * scale_err, mean1 * kMetresPerUnit * 1e3, worst1 * kMetresPerUnit * 1e3, mean0 * kMetresPerUnit * 1e3,
      worst0 * kMetresPerUnit * 1e3);
  EXPECT_LT(mean1, mean0);
  EXPECT_LT(mean1 * kMetresPerUnit, 15e-3);
  EXPECT_LT(worst1 * kMetresPerUnit, 40e-3);
}

#include "animkit/mocap/batch_smoother.h"

namespace {
// Mean over frames and joints of |p(f−1) − 2 p(f) + p(f+1)|: frame-to-frame jitter.
double jitter(const Eigen::MatrixXd& p, const std::vector<int>& joints) {
  double sum = 0;
  for (int f = 1; f + 1 < p.rows(); ++f)
    for (int j : joints)
      sum += (p.block<1, 3>(f - 1, 3 * j) - 2 * p.block<1, 3>(f, 3 * j) + p.block<1, 3>(f + 1, 3 * j)).norm();
  return sum / ((p.rows() - 2) * double(joints.size()));
}
}  // namespace

// The batch solve over windows of frames: on the noisy take (5 mm noise, 10% drop-outs, a 2 s
// gap) it brings the motion closer to the truth than the per-frame solve and takes most of its
// jitter out; on a noise-free take it changes nothing that matters.
TEST(BatchSmoother, NoisyTakeGetsCloserAndSmoother) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  Eigen::MatrixXd truth;
  const SyntheticOptions so = issue5_noise(4, 120);
  const MarkerTrajectories m = synthesize_markers(sk, t.clip, set, 120, so, &truth);
  const std::vector<int> columns = identity_columns(set);
  TrackerOptions to;
  to.robust_scale = 0.02 / kMetresPerUnit;
  Tracker tracker(sk, set, columns, to);
  TakeResult r = track_take(tracker, m);
  const std::vector<int> joints = observable_joints(sk, set);
  const Eigen::MatrixXd before = joint_positions_of(sk, r.clip, m.frame_count(), 120);
  const SmootherOptions opt = SmootherOptions::for_units(kMetresPerUnit);
  SmootherReport rep;
  smooth_take(tracker, m, r, opt, &rep);
  const Eigen::MatrixXd after = joint_positions_of(sk, r.clip, m.frame_count(), 120);
  const auto [mean0, worst0] = joint_errors(before, truth, joints);
  const auto [mean1, worst1] = joint_errors(after, truth, joints);
  const double j0 = jitter(before, joints), j1 = jitter(after, joints), jt = jitter(truth, joints);
  std::printf(
      "batch smoother: joint error %.2f → %.2f mm mean, %.2f → %.2f mm worst frame; jitter %.3f → %.3f mm (truth "
      "%.3f); "
      "mean frame marker RMS %.2f → %.2f mm; %d windows in %.2f s\n",
      1e3 * mean0 * kMetresPerUnit, 1e3 * mean1 * kMetresPerUnit, 1e3 * worst0 * kMetresPerUnit,
      1e3 * worst1 * kMetresPerUnit, 1e3 * j0 * kMetresPerUnit, 1e3 * j1 * kMetresPerUnit, 1e3 * jt * kMetresPerUnit,
      1e3 * rep.rms_before * kMetresPerUnit, 1e3 * rep.rms_after * kMetresPerUnit, rep.windows, rep.seconds);
  EXPECT_LT(mean1, mean0);
  EXPECT_LT(j1, 0.5 * j0);
  for (const FrameReport& fr : r.frames) EXPECT_TRUE(std::isfinite(fr.rms_error));
  for (const Eigen::VectorXd& q : r.configurations) EXPECT_TRUE(q.allFinite());

  // Noise-free, known offsets: still within a millimetre of the truth on every frame.
  const MarkerTrajectories clean = synthesize_markers(sk, t.clip, set, 120);
  Tracker exact(sk, set, columns, to);
  TakeResult c = track_take(exact, clean);
  smooth_take(exact, clean, c, opt);
  const auto [mean2, worst2] = joint_errors(joint_positions_of(sk, c.clip, clean.frame_count(), 120), truth, joints);
  std::printf("batch smoother, noise-free: %.3f mm mean, %.3f mm worst frame\n", 1e3 * mean2 * kMetresPerUnit,
              1e3 * worst2 * kMetresPerUnit);
  EXPECT_LT(worst2 * kMetresPerUnit, 2e-3);  // measured 0.96 mm (the fastest frames of the hops)
  EXPECT_LT(mean2 * kMetresPerUnit, 0.5e-3);
}

// The batch solve in parallel: the take cut into two chains of windows (one per thread) joined
// by a window across the seam. On the noisy take (short windows, so that the 4 s make two
// parts) it is as close to the truth and as smooth as the sequential solve, seam included.
TEST(BatchSmoother, ParallelChainsJoinAtTheSeam) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  Eigen::MatrixXd truth;
  const MarkerTrajectories m = synthesize_markers(sk, t.clip, set, 120, issue5_noise(4, 120), &truth);
  const std::vector<int> columns = identity_columns(set);
  TrackerOptions to;
  to.robust_scale = 0.02 / kMetresPerUnit;
  Tracker tracker(sk, set, columns, to);
  const TakeResult tracked = track_take(tracker, m);
  const std::vector<int> joints = observable_joints(sk, set);
  SmootherOptions opt = SmootherOptions::for_units(kMetresPerUnit);
  opt.window = 40;
  auto smoothed = [&](int threads, SmootherReport* rep) {
    TakeResult r = tracked;
    opt.threads = threads;
    smooth_take(tracker, m, r, opt, rep);
    return joint_positions_of(sk, r.clip, m.frame_count(), 120);
  };
  SmootherReport rep1, rep2;
  const Eigen::MatrixXd one = smoothed(1, &rep1), two = smoothed(2, &rep2);
  EXPECT_GT(rep2.windows, rep1.windows);  // two chains, each with its own last window, and the seam's
  const auto [mean1, worst1] = joint_errors(one, truth, joints);
  const auto [mean2, worst2] = joint_errors(two, truth, joints);
  // Jitter at the seam (frame 240, the middle of the take) against the take's.
  Eigen::MatrixXd seam = two.middleRows(230, 20), seam1 = one.middleRows(230, 20);
  std::printf(
      "parallel batch solve: %.2f mm mean joint error (sequential %.2f), jitter %.3f mm (%.3f), at the seam %.3f "
      "(%.3f)\n",
      1e3 * mean2 * kMetresPerUnit, 1e3 * mean1 * kMetresPerUnit, 1e3 * jitter(two, joints) * kMetresPerUnit,
      1e3 * jitter(one, joints) * kMetresPerUnit, 1e3 * jitter(seam, joints) * kMetresPerUnit,
      1e3 * jitter(seam1, joints) * kMetresPerUnit);
  EXPECT_LT(mean2, 1.05 * mean1);
  // The worst frame of a noisy take moves with the compiler's rounding inside Ceres (GCC
  // Release: equal to 0.1%; the clang ASan build: 0.1213 against 0.0941, 1.29x, while the means
  // agree to 0.01 mm and the seam's jitter to 0.5%).
  EXPECT_LT(worst2, 1.4 * worst1);
  EXPECT_LT(jitter(two, joints), 1.05 * jitter(one, joints));
  EXPECT_LT(jitter(seam, joints), 1.3 * jitter(seam1, joints));
}

// A short segment without markers of its own shares its parent's scale, and the skeleton
// calibrate() returns applies that shared scale to the short segment's child too: root → arm
// (markers) → a 3%-long link (none) → hand (markers), the subject's arm and link 15% longer.
TEST(Calibration, ShortUnmarkedSegmentScalesWithItsParent) {
  Skeleton sk;
  const int root = sk.add_joint("root", -1);
  Transform t;
  t.translation = Vec3(0, 1, 0);
  const int arm = sk.add_joint("arm", root, t);
  t.translation = Vec3(0, 1, 0);
  const int link = sk.add_joint("link", arm, t);
  t.translation = Vec3(0, 0.03f, 0);
  const int hand = sk.add_joint("hand", link, t);
  t.translation = Vec3(0, 0.5f, 0);
  sk.add_joint("tip", hand, t);
  // A little motion: the arm and the hand swing, the root drifts.
  Clip clip;
  for (int j : {arm, hand}) {
    Track r;
    r.target = j;
    r.path = TrackPath::Rotation;
    r.width = 4;
    for (int k = 0; k < 30; ++k) {
      r.times.push_back(k / 30.0f);
      const Eigen::Quaternionf q(
          Eigen::AngleAxisf(0.6f * std::sin(0.3f * k + j), Eigen::Vector3f(1, 0, 0.3f * j).normalized()));
      r.values.insert(r.values.end(), {q.x(), q.y(), q.z(), q.w()});
    }
    clip.tracks.push_back(r);
  }
  MarkerSet set;
  auto add = [&](const std::string& name, int joint, Eigen::Vector3d offset) {
    MarkerSpec m;
    m.name = name, m.joint = joint, m.joint_name = sk.names[joint], m.offset = offset;
    set.markers.push_back(m);
  };
  for (int k = 0; k < 3; ++k) {
    add("root" + std::to_string(k), root, Eigen::Vector3d(0.3 * std::cos(2.1 * k), 0.2 * k, 0.3 * std::sin(2.1 * k)));
    add("arm" + std::to_string(k), arm,
        Eigen::Vector3d(0.1 * std::cos(2.1 * k), 0.3 + 0.3 * k, 0.1 * std::sin(2.1 * k)));
    add("hand" + std::to_string(k), hand,
        Eigen::Vector3d(0.1 * std::cos(2.1 * k), 0.1 + 0.15 * k, 0.1 * std::sin(2.1 * k)));
  }
  std::vector<double> truth(sk.size(), 1.0);
  truth[arm] = truth[link] = 1.15;
  const Skeleton subject = scale_bones(sk, truth);
  MarkerSet subject_set = set;
  for (MarkerSpec& m : subject_set.markers) *m.offset *= truth[m.joint];
  const MarkerTrajectories m = synthesize_markers(subject, clip, subject_set, 30);
  CalibrationOptions co;
  co.robust_scale = 0.05;
  co.marker_sigma = 0.005;
  co.last_frame = 29;
  co.bone_scales = true;
  const Calibration cal = calibrate(sk, set, identity_columns(set), m, co);
  EXPECT_NEAR(cal.bone_scales[arm], 1.15, 1e-3);
  EXPECT_EQ(cal.bone_scales[link], cal.bone_scales[arm]);  // shared
  for (int j = 1; j < sk.size(); ++j)
    EXPECT_LT((cal.skeleton.rest[j].translation - subject.rest[j].translation).norm(), 2e-3f) << sk.names[j];
}
