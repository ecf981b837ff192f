// animkit solve from the command line: a synthetic take end to end, and bad input (exit codes,
// messages naming the file and the place, nothing written on error).
#include <gtest/gtest.h>

#include "animkit/io/storage.h"

#include "../test_support.h"
#include "animkit/io/bvh.h"
#include "animkit/io/load.h"
#include "animkit/io/marker_set.h"
#include "animkit/io/storage.h"
#include "animkit/io/trc.h"
#include "animkit/mocap/calibrate.h"
#include "animkit/mocap/synthetic.h"

using namespace animkit;
using test::shell_quote;
using test::TempDir;

namespace {

// A 1 s synthetic take (TRC, metres, Y-up) of the fairmotion test skeleton with a marker set.
// The skeleton is no person (the markers' height says nothing of its unit): the solves give
// --skeleton-units m.
struct Fixture {
  TempDir dir;
  std::string bvh = test::shared_path("data/bvh/fairmotion/sinusoidal.bvh");
  std::string trc, set_json;
  Fixture() {
    const Scene s = bvh_to_scene(load_bvh(bvh), "c");
    const MarkerSet set = mocap::make_bone_marker_set(s.skeleton, 0.1, 0.1);
    MarkerTrajectories m = mocap::synthesize_markers(s.skeleton, s.clips[0], set, 60);
    m.source_units = "m";
    trc = dir.file("take.trc");
    save_trc(m, trc);
    set_json = dir.file("set.json");
    test::write_text(set_json, format_marker_set(set));
  }
  std::string base() const {
    return "solve " + shell_quote(trc) + " --skeleton " + shell_quote(bvh) + " --skeleton-units m" + " --markerset " + shell_quote(set_json);
  }
};

}  // namespace

TEST(SolveCli, SolvesASyntheticTakeAndReports) {
  Fixture fx;
  const std::string out = fx.dir.file("out.bvh"), report = fx.dir.file("r.json"), filled = fx.dir.file("f.trc");
  const test::CommandResult r = test::run_cli(fx.base() + " --out " + shell_quote(out) + " --report " +
                                              shell_quote(report) + " --filled-markers " + shell_quote(filled));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = test::read_json(report);
  ASSERT_EQ(j["rms_error_m"].size(), j["frames"].get<size_t>());
  ASSERT_EQ(j["max_error_marker"].size(), j["frames"].get<size_t>());
  for (const auto& m : j["markers"]) EXPECT_EQ(m["frames_worst_over_4cm"].get<int>(), 0);
  for (const auto& e : j["rms_error_m"]) EXPECT_LT(e.get<double>(), 1e-4);  // known offsets, no noise (units m)
  EXPECT_GT(j["solve_frames_per_second"].get<double>(), 0);
  EXPECT_EQ(load_bvh(out).frame_count(), j["frames"].get<int>());
  EXPECT_EQ(load_trc(filled).frame_count(), j["frames"].get<int>());
}

// The summary line and the report give the whole take's time (calibration and smoothing
// included) and its worst frames; a names-only set is calibrated from the take with the joint
// centres named.
TEST(SolveCli, SummaryGivesTheWholeTimeAndTheWorstFrames) {
  Fixture fx;
  const MarkerSet given = load_marker_set(fx.set_json, bvh_to_scene(load_bvh(fx.bvh), "c").skeleton);
  MarkerSet names = given;
  for (MarkerSpec& m : names.markers) m.offset.reset();
  const std::string names_json = fx.dir.file("names.json"), report = fx.dir.file("r.json");
  test::write_text(names_json, format_marker_set(names));
  const test::CommandResult r =
      test::run_cli("solve " + shell_quote(fx.trc) + " --skeleton " + shell_quote(fx.bvh) + " --skeleton-units m" + " --markerset " +
                    shell_quote(names_json) + " --smooth --report " + shell_quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = test::read_json(report);
  EXPECT_NE(r.out.find("solved " + std::to_string(j["frames"].get<int>()) + " frames in "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("with calibration and smoothing; the per-frame solve"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("worst markers "), std::string::npos) << r.out;
  EXPECT_GE(j["total_seconds"].get<double>(), j["solve_seconds"].get<double>() + j["smoothing"]["seconds"].get<double>());
  EXPECT_LT(j["total_frames_per_second"].get<double>(), j["solve_frames_per_second"].get<double>());
  ASSERT_FALSE(j["worst_frames"].empty());
  const int worst = j["worst_frames"][0]["frame"].get<int>();
  for (const auto& e : j["max_error_m"]) EXPECT_LE(e.get<double>(), j["max_error_m"][worst].get<double>());
  EXPECT_TRUE(j["calibration"]["converged"].is_boolean());
  EXPECT_FALSE(j["calibration"]["joint_centres"].empty());
  // Noise-free markers fit to far below a millimetre: no warning, whether Ceres stopped by
  // convergence or at its iteration limit.
  EXPECT_LT(j["calibration"]["rms_after_m"].get<double>(), 1e-3);
  EXPECT_EQ(r.err.find("converg"), std::string::npos) << r.err;
}

// --smooth runs the batch solve after the per-frame one and reports it.
TEST(SolveCli, SmoothRunsTheBatchSolve) {
  Fixture fx;
  const std::string report = fx.dir.file("r.json"), out = fx.dir.file("out.bvh");
  const test::CommandResult r =
      test::run_cli(fx.base() + " --smooth --out " + shell_quote(out) + " --report " + shell_quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = test::read_json(report);
  EXPECT_GE(j["smoothing"]["windows"].get<int>(), 1);
  for (const auto& e : j["rms_error_m"])
    EXPECT_LT(e.get<double>(), 2e-3);  // noise-free: the smoothing costs under 2 mm
  EXPECT_EQ(load_bvh(out).frame_count(), j["frames"].get<int>());
  EXPECT_NE(test::run_cli("solve --help").out.find("--smooth"), std::string::npos);
}

// --calibrate on a marker set whose offsets are given (a subject calibration) refines them on
// the session's frames: with every offset displaced by 2 cm, the refined set fits the markers
// far better than the given one.
TEST(SolveCli, CalibrateRefinesGivenOffsets) {
  Fixture fx;
  const Scene s = bvh_to_scene(load_bvh(fx.bvh), "c");
  MarkerSet set = mocap::make_bone_marker_set(s.skeleton, 0.1, 0.1);
  for (size_t i = 0; i < set.markers.size(); ++i)
    *set.markers[i].offset += 0.02 * Eigen::Vector3d(i % 3 == 0, i % 3 == 1, i % 3 == 2);
  const std::string moved = fx.dir.file("moved.json");
  test::write_text(moved, format_marker_set(set));
  const std::string base =
      "solve " + shell_quote(fx.trc) + " --skeleton " + shell_quote(fx.bvh) + " --skeleton-units m" + " --markerset " + shell_quote(moved);
  auto mean_rms = [](const nlohmann::json& j) {
    double sum = 0;
    for (const auto& e : j["rms_error_m"]) sum += e.get<double>();
    return sum / j["rms_error_m"].size();
  };
  const std::string r0 = fx.dir.file("r0.json"), r1 = fx.dir.file("r1.json");
  ASSERT_EQ(test::run_cli(base + " --report " + shell_quote(r0)).exit_code, 0);
  const test::CommandResult r = test::run_cli(base + " --calibrate 0:59 --refine-prior 0 --report " + shell_quote(r1));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json given = test::read_json(r0), refined = test::read_json(r1);
  EXPECT_GT(mean_rms(given), 0.005);
  EXPECT_LT(mean_rms(refined), 0.1 * mean_rms(given));
  EXPECT_LT(refined["calibration"]["rms_after_m"].get<double>(),
            0.1 * refined["calibration"]["rms_before_m"].get<double>());
}

// --calibration-trial: the offsets (2 cm off) are calibrated on a separate trial of the same
// subject (here the motion sampled at 30 Hz, a file of its own), then the take is solved.
TEST(SolveCli, CalibrationTrialCalibratesOnAnotherFile) {
  Fixture fx;
  const Scene s = bvh_to_scene(load_bvh(fx.bvh), "c");
  MarkerSet set = mocap::make_bone_marker_set(s.skeleton, 0.1, 0.1);
  MarkerTrajectories trial = mocap::synthesize_markers(s.skeleton, s.clips[0], set, 30);
  trial.source_units = "m";
  const std::string trial_trc = fx.dir.file("trial.trc");
  save_trc(trial, trial_trc);
  for (size_t i = 0; i < set.markers.size(); ++i)
    *set.markers[i].offset += 0.02 * Eigen::Vector3d(i % 3 == 0, i % 3 == 1, i % 3 == 2);
  const std::string moved = fx.dir.file("moved.json"), report = fx.dir.file("r.json");
  test::write_text(moved, format_marker_set(set));
  const std::string base =
      "solve " + shell_quote(fx.trc) + " --skeleton " + shell_quote(fx.bvh) + " --skeleton-units m" + " --markerset " + shell_quote(moved);
  const test::CommandResult r = test::run_cli(base + " --calibration-trial " + shell_quote(trial_trc) +
                                              " --refine-prior 0 --report " + shell_quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = test::read_json(report);
  EXPECT_EQ(j["calibration"]["file"].get<std::string>(), trial_trc);
  EXPECT_LE(j["calibration"]["frames"].get<int>(), trial.frame_count());
  for (const auto& e : j["rms_error_m"]) EXPECT_LT(e.get<double>(), 1e-3);  // the take fits with the trial's offsets
  // --save-markerset keeps that calibration: the next take of the session solves with it as it is.
  const std::string saved = fx.dir.file("saved.json"), report2 = fx.dir.file("r2.json");
  ASSERT_EQ(test::run_cli(base + " --calibration-trial " + shell_quote(trial_trc) +
                          " --refine-prior 0 --save-markerset " + shell_quote(saved))
                .exit_code,
            0);
  const test::CommandResult again =
      test::run_cli("solve " + shell_quote(fx.trc) + " --skeleton " + shell_quote(fx.bvh) + " --skeleton-units m" + " --markerset " +
                    shell_quote(saved) + " --report " + shell_quote(report2));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json j2 = test::read_json(report2);
  EXPECT_FALSE(j2.contains("calibration"));
  for (const auto& e : j2["rms_error_m"]) EXPECT_LT(e.get<double>(), 1e-3);
  // Its frames are the trial's: a range past its end is an error naming it.
  const test::CommandResult past =
      test::run_cli(base + " --calibration-trial " + shell_quote(trial_trc) + " --calibrate " +
                    std::to_string(trial.frame_count()) + ":" + std::to_string(trial.frame_count() + 5));
  EXPECT_EQ(past.exit_code, 1);
  EXPECT_NE(past.err.find(trial_trc + ": --calibrate: first frame past the file's"), std::string::npos) << past.err;
  const test::CommandResult missing =
      test::run_cli(base + " --calibration-trial " + shell_quote(fx.dir.file("none.trc")));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.trc"), std::string::npos) << missing.err;
}

TEST(SolveCli, BadInputExitsOneNamingThePlaceAndWritesNothing) {
  Fixture fx;
  const std::string out = fx.dir.file("out.bvh");
  auto expect_error = [&](const std::string& args, const std::string& needle) {
    const test::CommandResult r = test::run_cli(args);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\n" << r.err;
  };
  std::string furlong = fx.base();
  furlong.replace(furlong.find("--skeleton-units m"), 18, "--skeleton-units furlong");
  expect_error(furlong + " --out " + shell_quote(out), "--skeleton-units");
  expect_error(fx.base() + " --calibrate 5:2 --out " + shell_quote(out), "--calibrate");
  expect_error(fx.base() + " --out " + shell_quote(fx.dir.file("out.fbx")), "unsupported extension");
  expect_error(fx.base() + " --save-markerset " + shell_quote(fx.dir.file("set.txt")), "unsupported extension");
  test::write_text(fx.dir.file("badset.json"), R"({"markers": [{"name": "x", "joint": "NoSuchJoint"}]})");
  expect_error("solve " + shell_quote(fx.trc) + " --skeleton " + shell_quote(fx.bvh) + " --skeleton-units m" + " --markerset " +
                   shell_quote(fx.dir.file("badset.json")),
               "markers[0].joint: the skeleton has no joint \"NoSuchJoint\"");
  test::write_text(fx.dir.file("noneset.json"),
                   R"({"markers": [{"name": "NotInTheFile", "joint": "base", "offset": [0, 0, 0]}]})");
  expect_error("solve " + shell_quote(fx.trc) + " --skeleton " + shell_quote(fx.bvh) + " --skeleton-units m" + " --markerset " +
                   shell_quote(fx.dir.file("noneset.json")),
               "names none of the file's markers");
  EXPECT_FALSE(test::fs::exists(out));
  EXPECT_EQ(test::run_cli("solve").exit_code, 2);
  // Negative prior widths and thread counts are usage errors naming the option.
  for (const std::string& bad :
       {" --placement-prior -0.01", " --refine-prior -1", " --robust-scale -0.5", " --threads -2"}) {
    const test::CommandResult r = test::run_cli(fx.base() + bad + " --out " + shell_quote(out));
    EXPECT_EQ(r.exit_code, 2) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find(bad.substr(1, bad.find(' ', 1) - 1)), std::string::npos) << r.err;
  }
  EXPECT_FALSE(test::fs::exists(out));
}

// render draws a take's markers in scene units with lines to the solved ones.
TEST(SolveCli, RenderShowsMarkersAndSolvedMarkers) {
  Fixture fx;
  const std::string filled = fx.dir.file("f.trc"), png = fx.dir.file("m.png");
  ASSERT_EQ(test::run_cli(fx.base() + " --filled-markers " + shell_quote(filled)).exit_code, 0);
  const test::CommandResult r =
      test::run_cli("render " + shell_quote(fx.bvh) + " --markers " + shell_quote(fx.trc) + " --solved-markers " +
                    shell_quote(filled) + " --skeleton-units m --time 0.5 --size 160x120 --out " + shell_quote(png));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(test::fs::exists(png));
  const test::CommandResult bad = test::run_cli("render " + shell_quote(fx.bvh) + " --solved-markers " +
                                                shell_quote(filled) + " --out " + shell_quote(fx.dir.file("n.png")));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--solved-markers: needs --markers"), std::string::npos) << bad.err;
  EXPECT_FALSE(test::fs::exists(fx.dir.file("n.png")));
}

// An OpenSim model as a ball joint per body (--ball-joints): its own markers, OpenSim's IK
// weights, plain least squares.
TEST(SolveCli, OpensimModelWithItsMarkersAndIkTasks) {
  const std::string dir = test::shared_path("data/markers/opensim/hamner_running/");
  TempDir tmp;
  const std::string report = tmp.file("r.json"), out = tmp.file("run.glb");
  const std::string base = "solve " + shell_quote(dir + "subject02_running.trc") + " --skeleton " +
                           shell_quote(dir + "subject02_registered.osim") + " --ball-joints";
  const test::CommandResult r =
      test::run_cli(base + " --ik-tasks " + shell_quote(dir + "Tasks_IK.xml") + " --robust-scale 0 --report " +
                    shell_quote(report) + " --out " + shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = test::read_json(report);
  EXPECT_EQ(j["frames"].get<int>(), 600);
  EXPECT_LT(j["mean_rms_error_m"].get<double>(), 0.02);  // measured 17.1 mm (OpenSim's own solution: 25.2)
  EXPECT_TRUE(test::fs::exists(out));
  // A task file that is not XML: exit 1 naming it and the line; a BVH skeleton needs --markerset.
  test::write_text(tmp.file("bad.xml"),
                   "<IKTaskSet>\n<IKMarkerTask name=\"Sternum\"><weight>-1</weight></IKMarkerTask></IKTaskSet>");
  const test::CommandResult bad = test::run_cli(base + " --ik-tasks " + shell_quote(tmp.file("bad.xml")));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("bad.xml: line 2 <weight>: the weight must be"), std::string::npos) << bad.err;
  const test::CommandResult usage =
      test::run_cli("solve " + shell_quote(dir + "subject02_running.trc") + " --skeleton " +
                    shell_quote(test::shared_path("data/bvh/cmu/01_01.bvh")));
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_NE(usage.err.find("--markerset"), std::string::npos) << usage.err;
}

// --coordinates: the take in the model's own coordinates, written as an OpenSim motion that
// drives the model again (--motion), with a report per coordinate; options of the ball-joint
// solve are usage errors there.
TEST(SolveCli, OpensimModelInItsOwnCoordinatesWritesAMot) {
  const std::string dir = test::shared_path("data/markers/opensim/gait2354_walk/");
  TempDir tmp;
  const std::string mot = tmp.file("walk.mot"), report = tmp.file("r.json");
  const std::string base = "solve " + shell_quote(dir + "subject01_walk1.trc") + " --skeleton " +
                           shell_quote(dir + "subject01_simbody.osim") + " --coordinates";
  const test::CommandResult r = test::run_cli(base + " --ik-tasks " + shell_quote(dir + "subject01_Setup_IK.xml") +
                                              " --out " + shell_quote(mot) + " --report " + shell_quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("in the model's 23 coordinates"), std::string::npos) << r.out;
  const StorageTable t = load_storage(mot);
  EXPECT_TRUE(t.in_degrees);
  ASSERT_EQ(t.labels.size(), 23u);
  EXPECT_EQ(t.times.size(), 151u);
  const nlohmann::json j = test::read_json(report);
  EXPECT_EQ(j["frames"].get<int>(), 151);
  EXPECT_EQ(j["coordinates"].size(), 23u);
  EXPECT_EQ(j["coordinates"][0]["name"].get<std::string>(), "pelvis_tilt");
  EXPECT_EQ(j["coordinates"][3]["unit"].get<std::string>(), "m");  // pelvis_tx
  EXPECT_LT(j["mean_rms_error_m"].get<double>(), 0.03);
  // The held coordinates: subtalar and mtp pulled to 0 with weight 1000.
  for (const auto& c : j["coordinates"])
    if (c["name"] == "mtp_angle_r") EXPECT_LT(std::abs(c["max"].get<double>()), 0.5);
  // The motion drives the model.
  const test::CommandResult pose = test::run_cli("pose " + shell_quote(dir + "subject01_simbody.osim") + " --motion " +
                                                 shell_quote(mot) + " --time 1.0 --json");
  ASSERT_EQ(pose.exit_code, 0) << pose.err;
  EXPECT_EQ(nlohmann::json::parse(pose.out)["clip"].get<std::string>(), "walk");
  // Usage errors: an option of the ball-joint solve, a skeleton that is not a model, .mot without it.
  for (const std::string& bad : {base + " --bone-scales", base + " --robust-scale 0.01",
                                 "solve " + shell_quote(dir + "subject01_walk1.trc") + " --skeleton " +
                                     shell_quote(test::shared_path("data/bvh/cmu/01_01.bvh")) + " --coordinates"}) {
    const test::CommandResult u = test::run_cli(bad);
    EXPECT_EQ(u.exit_code, 2) << bad << "\n" << u.err;
  }
  const std::string plain = "solve " + shell_quote(dir + "subject01_walk1.trc") + " --skeleton " +
                            shell_quote(dir + "subject01_simbody.osim");
  const test::CommandResult no_mot = test::run_cli(plain + " --ball-joints --out " + shell_quote(tmp.file("x.mot")));
  EXPECT_EQ(no_mot.exit_code, 1);
  EXPECT_FALSE(test::fs::exists(tmp.file("x.mot")));
  // The model's coordinates are the default for an .osim; a ball-joint option says to ask for them.
  const test::CommandResult by_default = test::run_cli(plain + " --threads 1");
  ASSERT_EQ(by_default.exit_code, 0) << by_default.err;
  EXPECT_NE(by_default.out.find("in the model's 23 coordinates"), std::string::npos) << by_default.out;
  const test::CommandResult scales = test::run_cli(plain + " --bone-scales");
  EXPECT_EQ(scales.exit_code, 2);
  EXPECT_NE(scales.err.find("--ball-joints"), std::string::npos) << scales.err;
}

namespace {

// A take of a subject `factor` times the fairmotion skeleton (every segment, and the marker
// set's offsets with them), with the set as placed on the skeleton itself (offsets known).
struct ScaledTake {
  TempDir dir;
  std::string bvh = test::shared_path("data/bvh/fairmotion/sinusoidal.bvh");
  Scene scene;
  std::string trc, set_json;
  explicit ScaledTake(double factor) {
    scene = bvh_to_scene(load_bvh(bvh), "c");
    const Skeleton subject = mocap::scale_bones(scene.skeleton, std::vector<double>(scene.skeleton.size(), factor));
    const MarkerSet set = mocap::make_bone_marker_set(scene.skeleton, 0.1, 0.1);
    MarkerSet subject_set = set;
    for (MarkerSpec& mk : subject_set.markers) *mk.offset *= factor;
    MarkerTrajectories m = mocap::synthesize_markers(subject, scene.clips[0], subject_set, 60);
    m.source_units = "m";
    trc = dir.file("take.trc");
    set_json = dir.file("set.json");
    save_trc(m, trc);
    test::write_text(set_json, format_marker_set(set));
  }
  std::string base() const {
    return "solve " + shell_quote(trc) + " --skeleton " + shell_quote(bvh) + " --skeleton-units m" + " --markerset " + shell_quote(set_json);
  }
};

}  // namespace

// --bone-scales: markers from a subject 10% larger than the skeleton (every segment, and the
// marker set's offsets with them), offsets known. Calibration finds the scale of every segment
// the markers measure, the report lists them and the solved BVH carries the scaled offsets, so
// the markers are fitted again.
TEST(SolveCli, BoneScalesFitALargerSubject) {
  const ScaledTake take(1.1);
  const TempDir& dir = take.dir;
  const std::string& bvh = take.bvh;
  const Scene& s = take.scene;
  const std::string &trc = take.trc, &set_json = take.set_json;
  const std::string out = dir.file("out.bvh"), report = dir.file("r.json");
  const test::CommandResult r = test::run_cli("solve " + shell_quote(trc) + " --skeleton " + shell_quote(bvh) + " --skeleton-units m" +
                                              " --markerset " + shell_quote(set_json) + " --bone-scales --out " +
                                              shell_quote(out) + " --report " + shell_quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = test::read_json(report);
  const auto& scales = j["calibration"]["bone_scales"];
  ASSERT_GE(scales.size(), 2u) << j["calibration"].dump();  // this skeleton: the two bones below its root
  const BvhData solved = load_bvh(out), original = load_bvh(bvh);
  for (const auto& [name, value] : scales.items()) {
    EXPECT_NEAR(value.get<double>(), 1.1, 0.005) << name;
    for (size_t b = 0; b < original.joints.size(); ++b)  // the segment's children moved with it
      if (original.joints[b].parent >= 0 && original.joints[original.joints[b].parent].name == name)
        EXPECT_NEAR((solved.joints[b].offset - value.get<double>() * original.joints[b].offset).norm(), 0, 1e-5)
            << name;
  }
  for (const auto& e : j["rms_error_m"]) EXPECT_LT(e.get<double>(), 1e-3);
  // The scaled skeleton (--out) and the set as solved (--save-markerset) solve the take again
  // without calibrating.
  const std::string saved = dir.file("saved.json"), report2 = dir.file("r2.json");
  ASSERT_EQ(test::run_cli("solve " + shell_quote(trc) + " --skeleton " + shell_quote(bvh) + " --skeleton-units m" + " --markerset " +
                          shell_quote(set_json) + " --bone-scales --save-markerset " + shell_quote(saved))
                .exit_code,
            0);
  ASSERT_EQ(test::run_cli("solve " + shell_quote(trc) + " --skeleton " + shell_quote(out) + " --skeleton-units m" + " --markerset " +
                          shell_quote(saved) + " --report " + shell_quote(report2))
                .exit_code,
            0);
  const nlohmann::json report2_json = test::read_json(report2);  // outlives the loop
  for (const auto& e : report2_json["rms_error_m"]) EXPECT_LT(e.get<double>(), 1e-3);
  // A glTF output carries the scaled bones in its nodes.
  const std::string glb = dir.file("out.glb");
  ASSERT_EQ(test::run_cli("solve " + shell_quote(trc) + " --skeleton " + shell_quote(bvh) + " --skeleton-units m" + " --markerset " +
                          shell_quote(set_json) + " --bone-scales --out " + shell_quote(glb))
                .exit_code,
            0);
  const Scene solved_glb = load_scene(glb);
  for (const auto& [name, value] : scales.items())
    for (int c = 0; c < s.skeleton.size(); ++c)
      if (s.skeleton.parents[c] >= 0 && s.skeleton.names[s.skeleton.parents[c]] == name) {
        const int g = solved_glb.skeleton.find(s.skeleton.names[c]);
        ASSERT_GE(g, 0) << s.skeleton.names[c];
        EXPECT_NEAR((solved_glb.skeleton.rest[g].translation.cast<double>() -
                     value.get<double>() * s.skeleton.rest[c].translation.cast<double>())
                        .norm(),
                    0, 1e-5)
            << s.skeleton.names[c];
      }
  // Without the scales the same markers do not fit the skeleton.
  const test::CommandResult plain =
      test::run_cli("solve " + shell_quote(trc) + " --skeleton " + shell_quote(bvh) + " --skeleton-units m" + " --markerset " +
                    shell_quote(set_json) + " --report " + shell_quote(report));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_GT(test::read_json(report)["mean_rms_error_m"].get<double>(), 5e-3);
}

// A subject beyond the scales' bounds (2.5× the skeleton): the scales stop at 2 and the solve
// says which segments reached the bound rather than pass the clipped sizes off as measured;
// the markers then miss by more than 5% of the skeleton's height, which is no fit: exit 1,
// nothing written.
TEST(SolveCli, BoneScalesAtTheirBoundAreReported) {
  const ScaledTake take(2.5);
  const std::string out = take.dir.file("out.bvh");
  const test::CommandResult r = test::run_cli(take.base() + " --bone-scales --out " + shell_quote(out));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("take.trc: --bone-scales: the scale of "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("reached its bound (0.5 or 2)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("take.trc: the markers do not fit the skeleton"), std::string::npos) << r.err;
  EXPECT_FALSE(test::fs::exists(out));
}

// Solving onto a glTF character writes the character back whole: its material, texture and UVs,
// its own walk beside the solved clip, its helper nodes as they were.
TEST(SolveCli, OntoAGltfCharacterKeepsWhatItBrought) {
  TempDir dir;
  const std::string glb = test::gltf_asset("CesiumMan.glb");
  const Scene s = load_scene(glb);
  const MarkerSet set = mocap::make_bone_marker_set(s.skeleton, 0.05, 0.05);
  MarkerTrajectories m = mocap::synthesize_markers(s.skeleton, s.clips[0], set, 30);
  m.source_units = "m";
  save_trc(m, dir.file("take.trc"));
  test::write_text(dir.file("set.json"), format_marker_set(set));
  const std::string out = dir.file("solved.glb");
  const test::CommandResult r =
      test::run_cli("solve " + shell_quote(dir.file("take.trc")) + " --skeleton " + shell_quote(glb) + " --markerset " +
                    shell_quote(dir.file("set.json")) + " --out " + shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Scene solved = load_scene(out);
  ASSERT_EQ(solved.clips.size(), 2u);
  EXPECT_EQ(solved.clips[0].name, s.clips[0].name);
  EXPECT_EQ(solved.clips[1].name, "solve");
  ASSERT_EQ(solved.materials.size(), 1u);
  EXPECT_GE(solved.materials[0].base_color_texture, 0);
  ASSERT_EQ(solved.images.size(), 1u);
  EXPECT_EQ(solved.images[0].bytes(), s.images[0].bytes());
  EXPECT_EQ(solved.meshes[0].primitives[0].texcoords, s.meshes[0].primitives[0].texcoords);
}
