// Inverse kinematics in an OpenSim model's own coordinates, against OpenSim's own IK solutions
// of the shared takes (the same model and weights have the same optimum), and its analytic
// Jacobian against differences.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>

#include "../test_support.h"
#include "animkit/ik/coordinate_ik.h"
#include "animkit/io/osim.h"
#include "animkit/io/storage.h"
#include "animkit/io/trc.h"

using namespace animkit;
using namespace animkit::ik;

namespace {

std::string opensim(const std::string& rel) { return test::shared_path("data/markers/opensim/" + rel); }

struct Case {
  OsimModel osim;
  Scene scene;
  CoordinateModel model;
  MarkerTrajectories take;
  std::vector<CoordinateMarker> markers;
  std::vector<CoordinateTask> tasks;
  std::vector<std::string> names;  // per marker
};

// The model's markers on the take's columns, weighed by an OpenSim task file (a marker without
// a task weighs 1, OpenSim's default) or all 1, and its coordinate tasks.
Case load_case(const std::string& model, const std::string& trc, const std::string& tasks = "") {
  Case c;
  c.osim = load_osim(opensim(model));
  c.scene = osim_to_scene(c.osim, model);
  c.model = osim_coordinate_model(c.osim, c.scene.skeleton, model);
  c.take = load_trc(opensim(trc));
  std::map<std::string, double> weight;
  if (!tasks.empty()) {
    for (const auto& [name, w] : load_osim_marker_weights(opensim(tasks))) weight[name] = w;
    for (const OsimCoordinateTask& t : load_osim_coordinate_tasks(opensim(tasks))) {
      const int k = c.model.find(t.name);
      if (k >= 0 && t.weight > 0)
        c.tasks.push_back({k, t.default_value ? c.model.coordinates[k].default_value : t.value, t.weight});
    }
  }
  for (const OsimMarkerPlacement& p : osim_marker_placements(c.osim, c.scene.skeleton, model)) {
    CoordinateMarker m;
    m.joint = p.joint;
    m.offset = p.offset;
    m.column = c.take.find(p.name);
    m.weight = weight.count(p.name) ? weight[p.name] : 1.0;
    c.markers.push_back(m);
    c.names.push_back(p.name);
  }
  return c;
}

struct Comparison {
  std::map<std::string, double> rms;  // per coordinate: degrees (rotational) or metres
  double our_marker_rms = 0, their_marker_rms = 0;  // mean over frames, metres
  double model_markers_rms = 0;  // ours against OpenSim's solved marker positions (.sto), metres
  double from_theirs_deg = 0;    // largest coordinate difference between our answers from the defaults and from OpenSim's
  int frames = 0, frames_we_fit_better = 0;
  std::map<std::string, double> mean_difference;      // ours − OpenSim's, mean over frames (degrees or metres)
  std::map<std::string, double> ours_rough, theirs_rough;  // RMS second difference frame to frame
};

// Solves the take's frames at the .mot's times (warm-started from the defaults) and compares
// with OpenSim's coordinates there; both solutions' marker RMS on the same model and markers.
Comparison compare(Case& c, const std::string& mot_file, const std::string& sto_file = "") {
  CoordinateIk ik(c.scene.skeleton, c.model, c.markers, c.tasks);
  const StorageTable mot = load_storage(opensim(mot_file));
  StorageTable sto;
  if (!sto_file.empty()) sto = load_storage(opensim(sto_file));
  Comparison out;
  std::map<std::string, double> sq;
  std::map<std::string, std::vector<double>> series_ours, series_theirs;
  Eigen::VectorXd q = c.model.defaults();
  double model_sq = 0;
  int model_n = 0;
  for (size_t r = 0; r < mot.times.size(); ++r) {
    const int f = static_cast<int>(std::lround(mot.times[r] * c.take.rate));  // the TRC's frame 1 at 0 s
    if (f < 0 || f >= c.take.frame_count()) continue;
    CoordinateIkResult res;
    ik.solve(c.take, f, q, res);
    EXPECT_TRUE(q.allFinite());
    Eigen::VectorXd theirs = c.model.defaults();
    for (size_t l = 0; l < mot.labels.size(); ++l) {
      const int k = c.model.find(mot.labels[l]);
      const Coordinate& co = c.model.coordinates[k];
      theirs[k] = mot.values(r, l) * (co.rotational && mot.in_degrees ? M_PI / 180 : 1.0);
      const double d = (q[k] - theirs[k]) * (co.rotational ? 180 / M_PI : 1.0);
      sq[co.name] += d * d;
      out.mean_difference[co.name] += d;
      series_ours[co.name].push_back(q[k] * (co.rotational ? 180 / M_PI : 1.0));
      series_theirs[co.name].push_back(theirs[k] * (co.rotational ? 180 / M_PI : 1.0));
    }
    c.model.complete(theirs);
    // Started from OpenSim's answer instead of the frame before, the solve lands on the same
    // optimum (a unique one), whose cost is at most that of OpenSim's answer.
    if (r % 20 == 0) {
      Eigen::VectorXd q2 = theirs;
      CoordinateIkResult r2;
      ik.solve(c.take, f, q2, r2);
      for (int k = 0; k < q.size(); ++k)
        if (c.model.coordinates[k].rotational)
          out.from_theirs_deg = std::max(out.from_theirs_deg, std::abs(q2[k] - q[k]) * 180 / M_PI);
    }
    // OpenSim's solution's marker RMS over the same markers.
    const Eigen::Matrix3Xd at = ik.marker_positions(theirs);
    double s = 0;
    int n = 0;
    for (size_t k = 0; k < c.markers.size(); ++k) {
      const CoordinateMarker& m = c.markers[k];
      if (m.weight <= 0 || m.column < 0 || !c.take.valid(f, m.column)) continue;
      s += (at.col(k) - c.take.at(f, m.column)).squaredNorm();
      ++n;
    }
    out.their_marker_rms += std::sqrt(s / std::max(1, n));
    double their_cost = 0;
    for (size_t k = 0; k < c.markers.size(); ++k) {
      const CoordinateMarker& m = c.markers[k];
      if (m.weight > 0 && m.column >= 0 && c.take.valid(f, m.column))
        their_cost += m.weight * (at.col(k) - c.take.at(f, m.column)).squaredNorm();
    }
    for (const CoordinateTask& t : c.tasks) their_cost += t.weight * std::pow(theirs[t.coordinate] - t.target, 2);
    out.frames_we_fit_better += res.cost <= their_cost * (1 + 1e-9);
    out.our_marker_rms += res.rms;
    if (!sto_file.empty()) {
      const Eigen::Matrix3Xd ours = ik.marker_positions(q);
      for (size_t k = 0; k < c.markers.size(); ++k)
        for (size_t l = 0; l < sto.labels.size(); ++l)
          if (sto.labels[l] == c.names[k] + "_tx") {
            model_sq += (ours.col(k) - sto.values.row(r).segment<3>(l).transpose()).squaredNorm();
            ++model_n;
          }
    }
    ++out.frames;
  }
  for (auto& [name, v] : sq) out.rms[name] = std::sqrt(v / out.frames);
  for (auto& [name, v] : out.mean_difference) v /= out.frames;
  auto roughness = [](const std::vector<double>& x) {
    double s2 = 0;
    for (size_t f = 1; f + 1 < x.size(); ++f) s2 += std::pow(x[f - 1] - 2 * x[f] + x[f + 1], 2);
    return x.size() > 2 ? std::sqrt(s2 / (x.size() - 2)) : 0.0;
  };
  for (auto& [name, x] : series_ours) out.ours_rough[name] = roughness(x);
  for (auto& [name, x] : series_theirs) out.theirs_rough[name] = roughness(x);
  out.our_marker_rms /= out.frames;
  out.their_marker_rms /= out.frames;
  out.model_markers_rms = model_n ? std::sqrt(model_sq / model_n) : 0;
  return out;
}

}  // namespace

// The analytic Jacobian (through spline-driven translations, oblique axes and body-fixed
// rotation sequences) against central differences, at a pose away from the defaults.
TEST(CoordinateIk, JacobianMatchesDifferences) {
  for (const char* model : {"hamner_running/subject02_registered.osim", "gait2354_walk/subject01_simbody.osim"}) {
    Case c = load_case(model, model[0] == 'h' ? "hamner_running/subject02_running.trc" : "gait2354_walk/subject01_walk1.trc");
    CoordinateIk ik(c.scene.skeleton, c.model, c.markers);
    Eigen::VectorXd q = c.model.defaults();
    for (int k = 0; k < q.size(); ++k) q[k] += 0.3 * std::sin(1.7 * k + 0.4);
    c.model.complete(q);
    const Eigen::MatrixXd J = ik.marker_jacobian(q);
    ASSERT_EQ(J.cols(), static_cast<Eigen::Index>(ik.free().size()));
    const double h = 1e-6;
    double worst = 0;
    for (size_t f = 0; f < ik.free().size(); ++f) {
      Eigen::VectorXd a = q, b = q;
      a[ik.free()[f]] += h;
      b[ik.free()[f]] -= h;
      const Eigen::Matrix3Xd pa = ik.marker_positions(a), pb = ik.marker_positions(b);
      const Eigen::Map<const Eigen::VectorXd> da(pa.data(), pa.size()), db(pb.data(), pb.size());
      worst = std::max(worst, (J.col(f) - (da - db) / (2 * h)).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-7) << model;
  }
}

// arm26 (2 coordinates), every marker weighed 1: OpenSim's arm26_InverseKinematics.mot to
// 0.0012° RMS (measured 2026-12-18; the issue asks 0.5°).
TEST(CoordinateIk, Arm26FollowsOpenSimsSolution) {
  Case c = load_case("arm26/arm26.osim", "arm26/arm26_elbow_flex.trc");
  const Comparison r = compare(c, "arm26/arm26_InverseKinematics.mot");
  ASSERT_EQ(r.rms.size(), 2u);
  for (const auto& [name, rms] : r.rms) EXPECT_LT(rms, 0.01) << name;
  EXPECT_NEAR(r.our_marker_rms, r.their_marker_rms, 1e-5);
  EXPECT_LT(r.from_theirs_deg, 0.01);
}

// gait2354's walk with subject01_Setup_IK.xml's marker and coordinate weights, t = 0.4–1.6 s:
// every coordinate within 0.036° RMS of OpenSim's, the pelvis within 0.01 mm, the marker RMS
// 21.942 mm against OpenSim's 21.944 mm (measured 2026-12-18; the issue asks 2°, 5 mm, 1 mm).
TEST(CoordinateIk, Gait2354FollowsOpenSimsSolution) {
  Case c = load_case("gait2354_walk/subject01_simbody.osim", "gait2354_walk/subject01_walk1.trc",
                     "gait2354_walk/subject01_Setup_IK.xml");
  ASSERT_EQ(c.tasks.size(), 4u);  // subtalar and mtp held at 0 with weight 1000
  const Comparison r = compare(c, "gait2354_walk/subject01_walk1_ik.mot");
  EXPECT_EQ(r.frames, 73);
  ASSERT_EQ(r.rms.size(), 23u);
  for (const auto& [name, rms] : r.rms) {
    const bool translation = !c.model.coordinates[c.model.find(name)].rotational;
    EXPECT_LT(rms, translation ? 0.0001 : 0.1) << name;
  }
  EXPECT_NEAR(r.our_marker_rms, r.their_marker_rms, 0.0001);
  EXPECT_EQ(r.frames_we_fit_better, r.frames);
  EXPECT_LT(r.from_theirs_deg, 0.01);
}

// Hamner running with Tasks_IK.xml. Here OpenSim's answer is not the optimum of this objective
// on the shipped model and markers: started from OpenSim's coordinates the solve descends, in
// every frame, to the answer it reaches from the frame before (within 0.01°), 7% lower in cost
// (24.5 mm marker RMS against OpenSim's 25.2 mm), the gain at the wrist markers (pro_sup 7–9°
// apart: the optimum is at its range's end, 0, where OpenSim stays 9° inside) and spread over
// the chain. The differences elsewhere are OpenSim's frame-to-frame jitter, not an offset: its
// coordinates are rougher (RMS second difference of pelvis tilt 1.52° against 0.27° here,
// lumbar extension 2.35° against 0.33°) while the mean differences stay under 0.4° on the legs,
// pelvis and trunk (1.2° at the right elbow) — an
// optimizer stopped early (its Setup_IK.xml asks an accuracy of 1e-4). The model is the same
// (its markers follow OpenSim's solved positions to 1 µm from OpenSim's coordinates,
// tests/io/osim_coordinates_test.cpp). The 2° RMS and 2 mm are therefore not met; this
// guards the measured figures (2026-12-18).
TEST(CoordinateIk, HamnerFitsBetterThanOpenSimsSolution) {
  Case c = load_case("hamner_running/subject02_registered.osim", "hamner_running/subject02_running.trc",
                     "hamner_running/Tasks_IK.xml");
  const Comparison r = compare(c, "hamner_running/subject02_running_ik.mot", "hamner_running/ik_model_marker_locations.sto");
  EXPECT_EQ(r.frames, 599);
  EXPECT_EQ(r.frames_we_fit_better, r.frames);
  EXPECT_LT(r.from_theirs_deg, 0.01);
  EXPECT_LT(r.our_marker_rms, r.their_marker_rms - 0.0005);
  for (const char* leg : {"knee_angle_r", "knee_angle_l", "ankle_angle_r", "ankle_angle_l", "hip_adduction_r",
                          "hip_adduction_l", "hip_rotation_r", "hip_rotation_l", "pelvis_list", "pelvis_rotation"})
    EXPECT_LT(r.rms.at(leg), 1.0) << leg;
  for (const char* leg : {"hip_flexion_r", "hip_flexion_l", "pelvis_tilt", "lumbar_extension"}) EXPECT_LT(r.rms.at(leg), 2.5) << leg;
  EXPECT_LT(r.model_markers_rms, 0.0035);
  for (const char* name : {"pelvis_tilt", "lumbar_extension", "hip_flexion_r", "hip_flexion_l", "arm_flex_r", "elbow_flex_r"}) {
    EXPECT_LT(r.ours_rough.at(name), 0.6 * r.theirs_rough.at(name)) << name;  // OpenSim's answer jitters
    EXPECT_LT(std::abs(r.mean_difference.at(name)), 1.5) << name;              // around ours
  }
}
