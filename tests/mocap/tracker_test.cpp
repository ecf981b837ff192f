// Full-body motion from synthetic markers made from real mocap (CMU 01_01 on its own skeleton).
#include <gtest/gtest.h>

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
std::vector<int> observable_joints(const Skeleton& sk, const MarkerSet& set) {
  std::vector<char> marked(sk.size(), 0);
  for (const MarkerSpec& m : set.markers) marked[m.joint] = 1;
  std::vector<int> out;
  for (int j = 0; j < sk.size(); ++j) {
    bool ok = true;
    for (int c = j, a = sk.parents[j]; a >= 0; c = a, a = sk.parents[a])
      if (sk.rest[c].translation.norm() > 0 && !marked[a]) ok = false;
    if (ok) out.push_back(j);
  }
  return out;
}

// Mean and max over frames of the mean joint position error over `joints`, skeleton units.
std::pair<double, double> joint_errors(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::vector<int>& joints) {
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

}  // namespace

TEST(Tracker, NoiseFreeKnownOffsetsRecoverTheMotion) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  ASSERT_GE(set.markers.size(), 30u);
  Eigen::MatrixXd truth;
  const MarkerTrajectories m = synthesize_markers(sk, t.clip, set, 120, {}, &truth);
  std::vector<int> columns;
  for (size_t i = 0; i < set.markers.size(); ++i) columns.push_back(static_cast<int>(i));
  Tracker tracker(sk, set, columns);
  const TakeResult r = track_take(tracker, m);
  const Eigen::MatrixXd solved = joint_positions_of(sk, r.clip, m.frame_count(), 120);
  const std::vector<int> joints = observable_joints(sk, set);
  EXPECT_GE(joints.size(), 28u);  // all but the finger and thumb stubs
  const auto [mean, worst] = joint_errors(solved, truth, joints);
  // Issue 5: mean joint position error < 0.5 mm on every frame.
  EXPECT_LT(worst * kMetresPerUnit, 0.5e-3) << "mean " << mean * kMetresPerUnit * 1e3 << " mm";
  for (const FrameReport& fr : r.frames) EXPECT_TRUE(std::isfinite(fr.rms_error));
  RecordProperty("solve_frames_per_second", std::to_string(m.frame_count() / r.seconds));
}

TEST(Tracker, NoisyTakeWithGapsStaysOnTrack) {
  const Take& t = cmu();
  const Skeleton& sk = t.scene.skeleton;
  const MarkerSet set = make_bone_marker_set(sk, 0.12);
  Eigen::MatrixXd truth;
  SyntheticOptions so;
  so.noise_sigma = 0.005 / kMetresPerUnit;  // 5 mm
  so.dropout = 0.10;
  so.gap_marker = 4;
  so.gap_start = 120;
  so.gap_frames = 240;  // 2 s
  const MarkerTrajectories m = synthesize_markers(sk, t.clip, set, 120, so, &truth);
  std::vector<int> columns;
  for (size_t i = 0; i < set.markers.size(); ++i) columns.push_back(static_cast<int>(i));
  Tracker tracker(sk, set, columns);
  const TakeResult r = track_take(tracker, m);
  const auto [mean, worst] = joint_errors(joint_positions_of(sk, r.clip, m.frame_count(), 120), truth, observable_joints(sk, set));
  EXPECT_LT(mean * kMetresPerUnit, 15e-3);
  EXPECT_LT(worst * kMetresPerUnit, 40e-3);
  EXPECT_GE(r.marker_missing[4], 240) << "the gap marker is missing for 2 s (plus random drop-outs)";
}
