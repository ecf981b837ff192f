// Real markers: CMU take 01_01 (41 markers, 120 Hz, 2751 frames) solved onto CMU's own
// skeleton for that take, compared with CMU's own solution of the same take (the cgspeed BVH
// conversion of its AMC: BVH frame k+1 = C3D frame k, manifest) after aligning the heading.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>

#include "../test_support.h"
#include "animkit/io/bvh.h"
#include "animkit/io/c3d.h"
#include "animkit/mocap/calibrate.h"
#include "animkit/mocap/synthetic.h"
#include "animkit/mocap/tracker.h"

namespace animkit::mocap {
namespace {

constexpr double kMetresPerUnit = 0.0254 / 0.45;  // CMU units: 1/0.45 inch

// The rotation about +Y and translation that best map a's joints onto b's (least squares over
// every frame and joint): C3D's ground axes and the AMC's differ by a heading, as the manifest
// notes (C3D X, Y, Z ↔ AMC Z, X, Y).
Eigen::Isometry3d heading_alignment(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::vector<int>& joints) {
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
  const double yaw = std::atan2(sxz, sxx);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = cb - T.linear() * ca;
  return T;
}

struct CmuSolve {
  double mean_joint_m = 0, worst_frame_m = 0;    ///< joint distance to CMU's solution, aligned
  double frames_rms_under_2cm = 0, frames_max_under_4cm = 0;
  double fps = 0;
};

CmuSolve solve_cmu(const std::string& marker_set_path) {
  const std::string dir = test::shared_path("data/");
  const Scene scene = bvh_to_scene(load_bvh(dir + "bvh/cmu/01_01.bvh"), "01_01");
  const Skeleton& sk = scene.skeleton;
  const MarkerTrajectories m = to_skeleton_frame(load_c3d(dir + "markers/cmu_01_01/01_01.c3d").markers, kMetresPerUnit, 'z');
  const MarkerSet set0 = load_marker_set(marker_set_path, sk);
  const std::vector<int> columns = bind_markers(set0, m, "01_01.c3d");
  CalibrationOptions co;
  co.robust_scale = 0.02 / kMetresPerUnit;
  co.guess_sigma = 0.01 / kMetresPerUnit;  // animkit solve's default
  co.marker_sigma = 0.005 / kMetresPerUnit;
  co.first_frame = 0;
  co.last_frame = 239;
  const MarkerSet set = calibrate_markers(sk, set0, columns, m, co);
  TrackerOptions to;
  to.robust_scale = 0.02 / kMetresPerUnit;
  Tracker tracker(sk, set, columns, to);
  const TakeResult r = track_take(tracker, m);
  const int nf = m.frame_count();

  // CMU's solution at the same instants: BVH frame k + 1 for C3D frame k.
  const Clip& cmu = scene.clips[0];
  const double period = cmu.sample_period;
  // joint_positions_of samples from the clip's first key: drop BVH frame 0 (the converter's rest
  // frame) so that sample k is BVH frame k + 1.
  Clip shifted = cmu;
  for (Track& tr : shifted.tracks) {
    tr.times.erase(tr.times.begin());
    tr.values.erase(tr.values.begin(), tr.values.begin() + tr.width);
  }
  const Eigen::MatrixXd ours = joint_positions_of(sk, r.clip, nf, m.rate);
  const Eigen::MatrixXd theirs = joint_positions_of(sk, shifted, nf, 1.0 / period);

  // The joints the markers see (not the finger stubs, nor zero-length helpers' duplicates).
  std::vector<int> joints;
  for (int j = 0; j < sk.size(); ++j) {
    const std::string& n = sk.names[j];
    if (n.find("Finger") != std::string::npos || n.find("Thumb") != std::string::npos || n.find("Fingers") != std::string::npos ||
        n.size() > 4 && n.substr(n.size() - 4) == "_end")
      continue;
    joints.push_back(j);
  }
  const Eigen::Isometry3d T = heading_alignment(ours, theirs, joints);
  CmuSolve out;
  for (int f = 0; f < nf; ++f) {
    double e = 0;
    for (int j : joints) e += (T * Eigen::Vector3d(ours.block<1, 3>(f, 3 * j).transpose()) - theirs.block<1, 3>(f, 3 * j).transpose()).norm();
    e = e / joints.size() * kMetresPerUnit;
    out.mean_joint_m += e / nf;
    out.worst_frame_m = std::max(out.worst_frame_m, e);
    out.frames_rms_under_2cm += (r.frames[f].rms_error * kMetresPerUnit < 0.02) / double(nf);
    out.frames_max_under_4cm += (r.frames[f].max_error * kMetresPerUnit < 0.04) / double(nf);
  }
  out.fps = nf / r.seconds;
  std::printf("CMU 01_01 with %s: joint distance to CMU's solution %.1f mm mean, %.1f mm worst frame; marker RMS < 2 cm on %.1f%% "
              "of frames, max < 4 cm on %.1f%%; %.0f frames/s; heading %.1f deg\n",
              marker_set_path.c_str(), 1e3 * out.mean_joint_m, 1e3 * out.worst_frame_m, 100 * out.frames_rms_under_2cm,
              100 * out.frames_max_under_4cm, out.fps, Eigen::AngleAxisd(T.linear()).angle() * 180 / M_PI);
  return out;
}

// Offsets calibrated freely (no placement template): the markers are fitted (RMS under 2 cm on
// 99.2% of frames) but the skeleton settles elsewhere in the marker cloud than CMU's — the neck
// chain and the clavicles carry no markers of their own, so nothing holds them: 88 mm mean
// joint distance (measured 2026-12-15).
TEST(CmuReal, UncalibratedSetFitsTheMarkers) {
  const CmuSolve s = solve_cmu(test::source_path("data/markersets/cmu41_uncalibrated.json"));
  EXPECT_GT(s.frames_rms_under_2cm, 0.99);
  EXPECT_GT(s.frames_max_under_4cm, 0.9);
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * s.mean_joint_m));
}

// With the anatomical placement template (data/markersets/cmu41_template.json) the skeleton
// sits where CMU's does to 44 mm mean (77 mm worst frame), half the distance without it. Issue
// 5 asks for < 30 mm: not met yet; this guards the measured figure against regressions.
TEST(CmuReal, PlacementTemplateHalvesTheDistanceToCmusSolution) {
  const CmuSolve s = solve_cmu(test::source_path("data/markersets/cmu41_template.json"));
  EXPECT_LT(s.mean_joint_m, 0.050);
  EXPECT_LT(s.worst_frame_m, 0.100);
  EXPECT_GT(s.frames_rms_under_2cm, 0.90);
  EXPECT_GT(s.frames_max_under_4cm, 0.80);
  EXPECT_GT(s.fps, 100.0);  // never stalls (the speed itself is measured in bench/mocap_bench)
  RecordProperty("mean_joint_distance_mm", std::to_string(1e3 * s.mean_joint_m));
}

}  // namespace
}  // namespace animkit::mocap
