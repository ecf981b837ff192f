// OpenSim's own example takes (manifest: markers/opensim) solved onto OpenSim's own models read
// from their .osim files, against OpenSim's inverse-kinematics results for the same TRC: the
// marker residuals of its solution (Hamner running: ik_model_marker_locations.sto) and its knee
// angle (both takes). animkit gives each body a ball joint at the OpenSim joint's centre, so it
// fits the markers at least as closely; the knee flexion is compared angle for angle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "../test_support.h"
#include "animkit/io/osim.h"
#include "animkit/io/trc.h"
#include "animkit/io/marker_set.h"
#include "animkit/mocap/tracker.h"
#include "animkit/skeleton/skeleton.h"

using namespace animkit;
using namespace animkit::mocap;

namespace {

// An OpenSim storage (.mot/.sto): the table after "endheader", by column name.
struct Storage {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  int column(const std::string& n) const {
    for (size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == n) return static_cast<int>(i);
    return -1;
  }
};

Storage load_storage(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.rfind("endheader", 0) != 0) {
  }
  Storage s;
  std::getline(in, line);
  std::istringstream names(line);
  for (std::string n; std::getline(names, n, '\t');) s.columns.push_back(n);
  while (std::getline(in, line)) {
    std::istringstream v(line);
    std::vector<double> row;
    for (double x; v >> x;) row.push_back(x);
    if (row.size() == s.columns.size()) s.rows.push_back(row);
  }
  return s;
}

struct OsimSolve {
  Scene scene;
  MarkerSet set;
  MarkerTrajectories markers;
  std::vector<int> columns;
  TakeResult take;
  std::vector<Eigen::Matrix3d> rotation(int frame, Tracker& tracker) const {
    std::vector<Transform> locals;
    tracker.pose(take.configurations[frame], locals);
    std::vector<Mat4> local(locals.size()), world(locals.size());
    local_matrices(locals, local);
    local_to_model(scene.skeleton.parents, local, world);
    std::vector<Eigen::Matrix3d> R;
    for (const Mat4& w : world) R.push_back(w.block<3, 3>(0, 0).cast<double>());
    return R;
  }
};

// Flexion of `child` relative to `parent` about the joint frame's z axis (OpenSim's knee axis),
// from the rest relative rotation: degrees.
double flexion_deg(const std::vector<Eigen::Matrix3d>& R, const std::vector<Eigen::Matrix3d>& rest, int parent,
                   int child) {
  const Eigen::Matrix3d rel = (rest[parent].transpose() * rest[child]).transpose() * (R[parent].transpose() * R[child]);
  return std::atan2(rel(1, 0), rel(0, 0)) * 180 / M_PI;
}

struct Fit {
  double rms_under_2cm = 0, max_under_4cm = 0, mean_rms_m = 0;
};

Fit fit_of(const std::vector<double>& rms, const std::vector<double>& mx) {
  Fit f;
  for (size_t k = 0; k < rms.size(); ++k) {
    f.rms_under_2cm += (rms[k] < 0.02) / double(rms.size());
    f.max_under_4cm += (mx[k] < 0.04) / double(rms.size());
    f.mean_rms_m += rms[k] / rms.size();
  }
  return f;
}

}  // namespace

TEST(OpensimReal, HamnerRunningFitsTheMarkersAsOpensimDoesAndFollowsItsKnee) {
  const std::string dir = test::shared_path("data/markers/opensim/hamner_running/");
  const OsimModel model = load_osim(dir + "subject02_registered.osim");
  const Scene scene = osim_to_scene(model, "subject02_registered.osim");
  const Skeleton& sk = scene.skeleton;
  EXPECT_EQ(sk.size(), 20);  // the manifest: 20 bodies
  MarkerSet set = marker_set_from_osim(model, sk, "subject02_registered.osim");
  EXPECT_EQ(set.markers.size(), 46u);
  EXPECT_TRUE(
      apply_marker_weights(set, load_osim_marker_weights(dir + "Tasks_IK.xml")).empty());  // OpenSim's own weights
  const MarkerTrajectories m = to_scene_frame(load_trc(dir + "subject02_running.trc"), 1.0, 'y');
  const std::vector<int> columns = bind_markers(set, m, "subject02_running.trc");
  // OpenSim's IK is plain weighted least squares: no robust loss (a scale far above any
  // residual), and iterations enough to converge on every frame.
  TrackerOptions to;
  to.robust_scale = 10.0;
  to.iterations = 10;
  Tracker tracker(sk, set, columns, to);
  const TakeResult take = track_take(tracker, m);

  // OpenSim's residuals: its model markers against the TRC, frame by frame (same time base).
  const Storage where = load_storage(dir + "ik_model_marker_locations.sto");
  ASSERT_GE(where.rows.size(), 599u);
  std::vector<double> os_rms, os_max, our_rms, our_max;
  double ws_os = 0, ws_us = 0, wsum = 0;  // OpenSim's objective: the weighted sum of squares
  std::vector<Eigen::Vector3d> pred;
  for (size_t k = 0; k < where.rows.size() && int(k) < m.frame_count(); ++k) {
    tracker.predict(take.configurations[k], pred);
    double s_os = 0, s_us = 0, mx_os = 0, mx_us = 0;
    int n = 0;
    for (size_t i = 0; i < set.markers.size(); ++i) {
      const int c = where.column(set.markers[i].name + "_tx");
      if (c < 0 || columns[i] < 0 || !m.valid(int(k), columns[i])) continue;
      const Eigen::Vector3d obs = m.at(int(k), columns[i]);
      const Eigen::Vector3d os(where.rows[k][c], where.rows[k][c + 1], where.rows[k][c + 2]);
      const double e_os = (os - obs).norm(), e_us = (pred[i] - obs).norm();
      s_os += e_os * e_os, s_us += e_us * e_us, mx_os = std::max(mx_os, e_os), mx_us = std::max(mx_us, e_us), ++n;
      const double w = set.markers[i].weight;
      ws_os += w * e_os * e_os, ws_us += w * e_us * e_us, wsum += w;
    }
    ASSERT_GT(n, 30);
    os_rms.push_back(std::sqrt(s_os / n)), os_max.push_back(mx_os);
    our_rms.push_back(std::sqrt(s_us / n)), our_max.push_back(mx_us);
  }
  const Fit os = fit_of(os_rms, os_max), us = fit_of(our_rms, our_max);
  std::printf(
      "Hamner running (%zu frames, the markers on both models): OpenSim's IK marker RMS %.1f mm mean, < 2 cm on %.1f%% "
      "of "
      "frames, max < 4 cm on %.1f%%; animkit %.1f mm, %.1f%%, %.1f%%\n",
      os_rms.size(), 1e3 * os.mean_rms_m, 100 * os.rms_under_2cm, 100 * os.max_under_4cm, 1e3 * us.mean_rms_m,
      100 * us.rms_under_2cm, 100 * us.max_under_4cm);
  std::printf(
      "Hamner running: weighted marker RMS (OpenSim's weights, its objective): OpenSim %.1f mm, animkit %.1f mm\n",
      1e3 * std::sqrt(ws_os / wsum), 1e3 * std::sqrt(ws_us / wsum));
  // A ball joint per body has more freedom than OpenSim's joints: a closer fit, on OpenSim's
  // own objective too (measured 2026-12-16: weighted 15.4 mm against 23.7; plain 17.1 against
  // 25.2; RMS under 2 cm on 100% of frames against 0%).
  EXPECT_LT(ws_us, ws_os);
  EXPECT_LT(us.mean_rms_m, os.mean_rms_m);
  EXPECT_GT(us.rms_under_2cm, 0.99);

  // The knee, angle for angle: OpenSim's knee_angle_r (rotation about the knee frame's z).
  const Storage ik = load_storage(dir + "subject02_running_ik.mot");
  const int kc = ik.column("knee_angle_r");
  ASSERT_GE(kc, 0);
  const int femur = sk.find("femur_r"), tibia = sk.find("tibia_r");
  ASSERT_GE(femur, 0);
  ASSERT_GE(tibia, 0);
  std::vector<Eigen::Matrix3d> rest;
  for (const Mat4& w : rest_model_matrices(sk)) rest.push_back(w.block<3, 3>(0, 0).cast<double>());
  OsimSolve view{scene, set, m, columns, take};
  double sum2 = 0, worst = 0;
  for (size_t k = 0; k < ik.rows.size() && int(k) < m.frame_count(); ++k) {
    const double d = flexion_deg(view.rotation(int(k), tracker), rest, femur, tibia) - ik.rows[k][kc];
    sum2 += d * d;
    worst = std::max(worst, std::abs(d));
  }
  const double rms_deg = std::sqrt(sum2 / ik.rows.size());
  std::printf("Hamner running: knee flexion against OpenSim's knee_angle_r: %.1f deg RMS, %.1f deg worst\n", rms_deg,
              worst);
  EXPECT_LT(rms_deg, 4.0);  // measured 2.8 deg RMS, 5.4 worst
  EXPECT_LT(worst, 10.0);
}

TEST(OpensimReal, GaitWalkFitsTheMarkersAndFollowsOpensimsKnee) {
  const std::string dir = test::shared_path("data/markers/opensim/gait2354_walk/");
  const OsimModel model = load_osim(dir + "subject01_simbody.osim");
  const Scene scene = osim_to_scene(model, "subject01_simbody.osim");
  const Skeleton& sk = scene.skeleton;
  MarkerSet set = marker_set_from_osim(model, sk, "subject01_simbody.osim");
  apply_marker_weights(set, load_osim_marker_weights(dir + "subject01_Setup_IK.xml"));  // OpenSim's own weights
  const MarkerTrajectories m = to_scene_frame(load_trc(dir + "subject01_walk1.trc"), 1.0, 'y');
  const std::vector<int> columns = bind_markers(set, m, "subject01_walk1.trc");
  TrackerOptions to;  // as OpenSim: plain weighted least squares
  to.robust_scale = 10.0;
  to.iterations = 10;
  Tracker tracker(sk, set, columns, to);
  const TakeResult take = track_take(tracker, m);
  std::vector<double> rms, mx;
  for (const FrameReport& fr : take.frames) rms.push_back(fr.rms_error), mx.push_back(fr.max_error);
  const Fit us = fit_of(rms, mx);
  const Storage ik = load_storage(dir + "subject01_walk1_ik.mot");
  const int kc = ik.column("knee_angle_r"), tc = ik.column("time");
  ASSERT_GE(kc, 0);
  const int femur = sk.find("femur_r"), tibia = sk.find("tibia_r");
  std::vector<Eigen::Matrix3d> rest;
  for (const Mat4& w : rest_model_matrices(sk)) rest.push_back(w.block<3, 3>(0, 0).cast<double>());
  OsimSolve view{scene, set, m, columns, take};
  double sum2 = 0, worst = 0;
  for (const auto& row : ik.rows) {
    const int f = static_cast<int>(std::lround(row[tc] * m.rate));  // the TRC's frame at that time
    ASSERT_LT(f, m.frame_count());
    const double d = flexion_deg(view.rotation(f, tracker), rest, femur, tibia) - row[kc];
    sum2 += d * d;
    worst = std::max(worst, std::abs(d));
  }
  const double rms_deg = std::sqrt(sum2 / ik.rows.size());
  std::printf(
      "gait2354 walk: animkit marker RMS %.1f mm mean, < 2 cm on %.1f%% of frames, max < 4 cm on %.1f%%; knee flexion "
      "against OpenSim's: %.1f deg RMS, %.1f deg worst\n",
      1e3 * us.mean_rms_m, 100 * us.rms_under_2cm, 100 * us.max_under_4cm, rms_deg, worst);
  // Measured 2026-12-16: 21.1 mm mean marker RMS (the acromion markers sit 7 cm from where
  // this torso-only model puts them, and OpenSim weighs them 0.5), knee 2.2 deg RMS, 4.0 worst.
  EXPECT_LT(us.mean_rms_m, 0.025);
  EXPECT_LT(rms_deg, 4.0);
  EXPECT_LT(worst, 8.0);
}

// Per-segment scales on a model OpenSim's Scale tool already fitted to this runner
// (`animkit solve --bone-scales`, first second, the model's markers moving with their bodies):
// the scales stay near 1 and the marker fit tightens. Measured 2026-12-16: 17.1 → 15.9 mm
// mean RMS; scales 0.90 (torso) to 1.27 (talus_l, a 6.5 cm link traded against the tibia).
TEST(OpensimReal, HamnerBoneScalesStayNearTheScaledModelAndTightenTheFit) {
  const std::string dir = test::shared_path("data/markers/opensim/hamner_running/");
  test::TempDir tmp;
  const std::string report = tmp.file("r.json");
  const std::string base = "solve " + test::shell_quote(dir + "subject02_running.trc") + " --skeleton " +
                           test::shell_quote(dir + "subject02_registered.osim") + " --ball-joints --ik-tasks " +
                           test::shell_quote(dir + "Tasks_IK.xml") + " --robust-scale 0 --threads 2 --report " +
                           test::shell_quote(report);
  const test::CommandResult plain = test::run_cli(base);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const double rms_plain = test::read_json(report)["mean_rms_error_m"].get<double>();
  const test::CommandResult scaled = test::run_cli(base + " --bone-scales");
  ASSERT_EQ(scaled.exit_code, 0) << scaled.err;
  const nlohmann::json j = test::read_json(report);
  const double rms_scaled = j["mean_rms_error_m"].get<double>();
  const auto& scales = j["calibration"]["bone_scales"];
  std::printf("Hamner running, bone scales: marker RMS %.1f -> %.1f mm mean; scales %s\n", 1e3 * rms_plain,
              1e3 * rms_scaled, scales.dump().c_str());
  EXPECT_LT(rms_scaled, rms_plain);
  for (const char* body : {"pelvis", "femur_r", "femur_l", "tibia_r", "tibia_l", "torso"}) {
    ASSERT_TRUE(scales.contains(body)) << body;
    EXPECT_NEAR(scales[body].get<double>(), 1.0, 0.12) << body;
  }
  for (const auto& [body, k] : scales.items()) {
    EXPECT_GT(k.get<double>(), 0.8) << body;
    EXPECT_LT(k.get<double>(), 1.35) << body;
  }
}

#include "animkit/mocap/calibrate.h"

// OpenSim's scaling workflow: the gait2354 model shrunk to 90% (every body, its markers with
// it) is scaled back on the subject's static trial (subject01_static.trc, from which OpenSim
// scaled this model), then the walk is solved on it. Every marked body comes back to the
// subject's size, and the walk fits its markers and follows OpenSim's knee as on the model
// OpenSim scaled. (On the unshrunk model the same calibration finds every scale 1.000 and fits
// the static trial to 0.8 mm RMS: the same scaling as OpenSim's, measured 2026-12-16.)
TEST(OpensimReal, GaitModelScaledOnTheStaticTrial) {
  const std::string dir = test::shared_path("data/markers/opensim/gait2354_walk/");
  const OsimModel model = load_osim(dir + "subject01_simbody.osim");
  const Scene scene = osim_to_scene(model, "subject01_simbody.osim");
  const Skeleton small = scale_bones(scene.skeleton, std::vector<double>(scene.skeleton.size(), 0.9));
  MarkerSet set = marker_set_from_osim(model, scene.skeleton, "subject01_simbody.osim");
  apply_marker_weights(set, load_osim_marker_weights(dir + "subject01_Setup_IK.xml"));
  for (MarkerSpec& s : set.markers) *s.offset *= 0.9;
  const MarkerTrajectories stat = to_scene_frame(load_trc(dir + "subject01_static.trc"), 1.0, 'y');
  CalibrationOptions co;  // animkit solve --bone-scales --calibration-trial subject01_static.trc
  co.robust_scale = 0.02;
  co.marker_sigma = 0.005;
  co.first_frame = 0;
  co.last_frame = stat.frame_count() - 1;
  co.refine_known = true;
  co.known_sigma = 0.004;
  co.bone_scales = true;
  CalibrationReport rep;
  const Calibration cal = calibrate(small, set, bind_markers(set, stat, "subject01_static.trc"), stat, co, &rep);
  std::string listed;
  for (const char* body : {"pelvis", "femur_r", "femur_l", "tibia_r", "tibia_l", "calcn_r", "calcn_l", "torso"}) {
    const double k = cal.bone_scales[scene.skeleton.find(body)];
    listed += std::string(" ") + body + " " + std::to_string(k);
    EXPECT_NEAR(k * 0.9, 1.0, 0.01) << body;
  }
  std::printf("gait2354 90%% model scaled on the static trial (RMS %.1f mm):%s\n", 1e3 * rep.rms_after, listed.c_str());
  EXPECT_LT(rep.rms_after, 0.005);
  TrackerOptions to;  // as OpenSim: plain weighted least squares
  to.robust_scale = 10.0;
  to.iterations = 10;

  const MarkerTrajectories walk = to_scene_frame(load_trc(dir + "subject01_walk1.trc"), 1.0, 'y');
  auto mean_rms = [&](const Skeleton& sk, const MarkerSet& s) {
    Tracker tracker(sk, s, bind_markers(s, walk, "subject01_walk1.trc"), to);
    const TakeResult take = track_take(tracker, walk);
    double sum = 0;
    for (const FrameReport& fr : take.frames) sum += fr.rms_error / take.frames.size();
    return sum;
  };
  // The returned skeleton and set are the ones the calibration fitted (segments without markers
  // of their own, talus and toes, scaled with their parents): the static trial tracks on them
  // as closely as the calibration fitted it.
  {
    Tracker tracker(cal.skeleton, cal.set, bind_markers(cal.set, stat, "subject01_static.trc"), to);
    double sum = 0;
    for (const FrameReport& fr : track_take(tracker, stat).frames) sum += fr.rms_error / stat.frame_count();
    EXPECT_LT(sum, rep.rms_after + 0.0005);
  }
  const double shrunk = mean_rms(small, set), rescaled = mean_rms(cal.skeleton, cal.set);
  std::printf(
      "gait2354 walk: marker RMS %.1f mm mean on the 90%% model, %.1f mm after scaling it on the static trial\n",
      1e3 * shrunk, 1e3 * rescaled);
  EXPECT_LT(rescaled, 0.025);  // as on OpenSim's scaled model (21.1 mm)
  EXPECT_LT(rescaled, 0.7 * shrunk);
}
