// The batch solve in a model's own coordinates: on markers made from a known motion (OpenSim's
// gait2354 walk solution driving its model) with 5 mm noise, the smoothed answer is closer to
// the motion than the per-frame one; on the real take it smooths without losing the fit.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../test_support.h"
#include "animkit/ik/coordinate_ik.h"
#include "animkit/io/osim.h"
#include "animkit/io/storage.h"
#include "animkit/io/trc.h"
#include "animkit/mocap/coordinate_smoother.h"
#include "animkit/mocap/coordinate_take.h"

using namespace animkit;

namespace {

std::string gait(const std::string& f) { return test::shared_path("data/markers/opensim/gait2354_walk/" + f); }

struct Model {
  OsimModel osim = load_osim(gait("subject01_simbody.osim"));
  Scene scene = osim_to_scene(osim, "subject01_simbody.osim");
  CoordinateModel cm = osim_coordinate_model(osim, scene.skeleton, "subject01_simbody.osim");
};

// RMS over frames and the free rotational coordinates of (a − b), degrees.
double coordinate_rms_deg(const CoordinateModel& cm, const std::vector<int>& free, const Eigen::MatrixXd& a,
                          const Eigen::MatrixXd& b) {
  double sq = 0;
  int n = 0;
  for (int c : free)
    if (cm.coordinates[c].rotational)
      for (Eigen::Index f = 0; f < a.rows(); ++f) sq += std::pow((a(f, c) - b(f, c)) * 180 / M_PI, 2), ++n;
  return std::sqrt(sq / n);
}

}  // namespace

TEST(CoordinateSmoother, CloserToAKnownMotionThanThePerFrameSolve) {
  const Model md;
  const StorageTable mot = load_storage(gait("subject01_walk1_ik.mot"));
  const int frames = static_cast<int>(mot.times.size()), nc = static_cast<int>(md.cm.coordinates.size());
  // The truth: OpenSim's coordinates; the markers: the model's at them, with 5 mm noise.
  Eigen::MatrixXd truth(frames, nc);
  std::vector<ik::CoordinateMarker> markers;
  for (const OsimMarkerPlacement& p : osim_marker_placements(md.osim, md.scene.skeleton, "m"))
    markers.push_back({p.joint, p.offset, static_cast<int>(markers.size()), 1.0});
  ik::CoordinateIk ik(md.scene.skeleton, md.cm, markers);
  MarkerTrajectories m;
  m.rate = 60;
  for (size_t k = 0; k < markers.size(); ++k) m.names.push_back("m" + std::to_string(k));
  m.positions.resize(frames, 3 * markers.size());
  m.valid.setConstant(frames, markers.size(), true);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.005);
  for (int f = 0; f < frames; ++f) {
    Eigen::VectorXd q = md.cm.defaults();
    for (size_t l = 0; l < mot.labels.size(); ++l) {
      const int c = md.cm.find(mot.labels[l]);
      q[c] = mot.values(f, l) * (md.cm.coordinates[c].rotational ? M_PI / 180 : 1.0);
    }
    md.cm.complete(q);
    truth.row(f) = q.transpose();
    const Eigen::Matrix3Xd x = ik.marker_positions(q);
    for (size_t k = 0; k < markers.size(); ++k)
      for (int c = 0; c < 3; ++c) m.positions(f, 3 * k + c) = x(c, k) + noise(rng);
  }
  // Per frame, then smoothed.
  Eigen::MatrixXd q_all(frames, nc);
  std::vector<ik::CoordinateIkResult> results(frames);
  Eigen::VectorXd q = md.cm.defaults();
  for (int f = 0; f < frames; ++f) {
    ik.solve(m, f, q, results[f]);
    q_all.row(f) = q.transpose();
  }
  const double per_frame = coordinate_rms_deg(md.cm, ik.free(), q_all, truth);
  mocap::CoordinateSmootherReport rep;
  mocap::CoordinateSmootherOptions so;
  so.window = 40;  // 73 frames: two windows, the second holding the first's last two frames
  mocap::smooth_coordinates(ik, m, q_all, results, so, &rep);
  const double smoothed = coordinate_rms_deg(md.cm, ik.free(), q_all, truth);
  EXPECT_EQ(rep.rejected_windows, 0);
  EXPECT_EQ(rep.windows, 2);
  // Measured 2026-12-18: 1.33° RMS per frame, 0.97° smoothed.
  EXPECT_LT(smoothed, 0.8 * per_frame) << "per frame " << per_frame << "°, smoothed " << smoothed << "°";
  EXPECT_TRUE(q_all.allFinite());
  // The fit stays that of the noise: no worse than the true motion's own (5 mm per axis, 8.7 mm
  // in 3-D).
  double truth_rms = 0;
  for (int f = 0; f < frames; ++f) {
    const Eigen::Matrix3Xd x = ik.marker_positions(truth.row(f).transpose());
    double sq = 0;
    for (size_t k = 0; k < markers.size(); ++k) sq += (x.col(k) - m.at(f, static_cast<int>(k))).squaredNorm();
    truth_rms += std::sqrt(sq / markers.size()) / frames;
  }
  EXPECT_LT(rep.rms_after, truth_rms);
  EXPECT_NEAR(truth_rms, 0.005 * std::sqrt(3.0), 0.0005);
  EXPECT_GT(rep.rms_after, rep.rms_before);  // it gives up a little fit for the motion
}

// The real walk through solve_coordinates_take with smoothing: smoother, barely looser.
TEST(CoordinateSmoother, RealWalkSmoothsWithoutLosingTheFit) {
  mocap::CoordinateTakeInput in;
  in.model = load_osim(gait("subject01_simbody.osim"));
  in.model_file = "subject01_simbody.osim";
  in.markers = load_trc(gait("subject01_walk1.trc"));
  in.markers_file = "subject01_walk1.trc";
  in.marker_weights = load_osim_marker_weights(gait("subject01_Setup_IK.xml"));
  in.coordinate_tasks = load_osim_coordinate_tasks(gait("subject01_Setup_IK.xml"));
  mocap::CoordinateTakeOptions o;
  o.marker_up = 'y';
  o.threads = 1;
  const mocap::CoordinateTakeResult plain = mocap::solve_coordinates_take(in, o);
  o.smooth = true;
  o.smoother.window = 60;
  const mocap::CoordinateTakeResult smooth = mocap::solve_coordinates_take(in, o);
  ASSERT_TRUE(smooth.report.smoothed);
  EXPECT_EQ(smooth.report.smoothing.rejected_windows, 0);
  EXPECT_GE(smooth.report.smoothing.windows, 3);
  EXPECT_LT(smooth.report.mean_rms_error_m, plain.report.mean_rms_error_m + 0.0015);
  auto roughness = [](const StorageTable& t, const std::string& name) {
    size_t c = 0;
    while (t.labels[c] != name) ++c;
    double s = 0;
    for (Eigen::Index f = 1; f + 1 < t.values.rows(); ++f)
      s += std::pow(t.values(f - 1, c) - 2 * t.values(f, c) + t.values(f + 1, c), 2);
    return std::sqrt(s / (t.values.rows() - 2));
  };
  for (const char* name : {"pelvis_tilt", "hip_flexion_r", "knee_angle_r", "ankle_angle_r", "lumbar_extension"})
    EXPECT_LT(roughness(smooth.motion, name), roughness(plain.motion, name)) << name;
}
