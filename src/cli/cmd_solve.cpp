// animkit solve MARKERS.(c3d|trc) --skeleton SKEL.(bvh|glb|gltf|osim) [--markerset MAP.json]
//   [--skeleton-units m|cm|mm|in|METRES_PER_UNIT] [--marker-up y|z] [--calibrate FIRST:LAST] [--calibration-trial TRIAL.(c3d|trc)]
//   [--placement-prior METRES] [--refine-prior METRES] [--bone-scales [--scale-prior SIGMA]] [--threads N] [--smooth] [--ik-tasks TASKS.xml] [--robust-scale METRES]
//   [--out MOTION.(bvh|glb)] [--report REPORT.json] [--save-markerset SET.json] [--filled-markers OUT.trc] [--json]
#include <unistd.h>

#include <charconv>
#include <sstream>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "animkit/core/error.h"
#include "animkit/core/text.h"
#include "animkit/core/file_io.h"
#include "animkit/io/bvh.h"
#include "animkit/io/c3d.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/io/trc.h"
#include "animkit/io/osim.h"
#include "animkit/mocap/batch_smoother.h"
#include "animkit/mocap/calibrate.h"
#include "animkit/mocap/marker_set.h"
#include "animkit/mocap/tracker.h"
#include "cli_common.h"

namespace animkit::cli {

Runner add_solve(CLI::App& app) {
  struct Opts {
    std::string markers, skeleton, markerset, ik_tasks, units = "m", up, calibrate, calibration_trial, out, report, filled, save_set;
    double placement_sigma = 0.01, refine_sigma = 0.004, robust_scale = 0.02, scale_sigma = 0.1;
    int threads = 0;
    bool json = false, smooth = false, bone_scales = false;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("MARKERS", o->markers, "Marker trajectories (.c3d or .trc)")->required();
  app.add_option("--skeleton", o->skeleton,
                 "Skeleton to solve (.bvh, .glb, .gltf: its rest pose; .osim: an OpenSim 4 model, a ball joint per body)")
      ->required();
  app.add_option("--markerset", o->markerset,
                 "Marker set JSON: marker → joint, offset, weight (default for an .osim skeleton: the model's own markers)");
  app.add_option("--ik-tasks", o->ik_tasks,
                 "OpenSim IK task set (Tasks_IK.xml or Setup_IK.xml): its marker weights replace the marker set's (not applied: 0)");
  app.add_option("--skeleton-units", o->units, "Skeleton length unit: m, cm, mm, in, or metres per unit (default m)");
  app.add_option("--marker-up", o->up, "Up axis of the markers (y or z; default from C3D POINT:Y_SCREEN, else y)")
      ->check(CLI::IsMember({"y", "z"}));
  app.add_option("--calibrate", o->calibrate, "Calibrate marker offsets on frames FIRST:LAST (0-based, inclusive)");
  app.add_option("--calibration-trial", o->calibration_trial,
                 "Calibrate on this trial of the same subject (.c3d or .trc: a static pose or a range-of-motion take) instead of "
                 "the take; --calibrate then names its frames (default: all of it)");
  app.add_option("--placement-prior", o->placement_sigma,
                 "Calibration: how far (metres, 1 sigma) a marker with a \"guess\" may move from it (0: no pull)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--refine-prior", o->refine_sigma,
                 "Calibration: how far (metres, 1 sigma) an offset the marker set gives may move when --calibrate refines it (0: no pull)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag("--bone-scales", o->bone_scales,
               "Calibration: also fit a length scale per bone, for a skeleton that is not the subject's own (calibrates on the "
               "first second unless --calibrate or --calibration-trial says otherwise); the solved motion carries the scaled bones");
  app.add_option("--scale-prior", o->scale_sigma,
                 "With --bone-scales: how far (1 sigma, as a fraction) a segment's scale may move from 1 against a 5 mm marker residual")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--robust-scale", o->robust_scale,
                 "Metres: a marker residual this large weighs half (Cauchy loss); 0: plain weighted least squares, as OpenSim's IK")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--threads", o->threads, "Threads for the per-frame solve and the batch solve, over consecutive chunks of the take (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", o->out, "Write the solved motion (.bvh with the skeleton's layout, or .glb/.gltf)");
  app.add_option("--report", o->report, "Write a JSON report (errors per frame and per marker, speed)");
  app.add_option("--filled-markers", o->filled, "Write the markers predicted by the solved skeleton, gaps filled (.trc)");
  app.add_option("--save-markerset", o->save_set,
                 "Write the marker set as solved (calibrated offsets; with --bone-scales for the skeleton --out writes), to solve "
                 "further takes of the session without calibrating again (.json)");
  app.add_flag("--smooth", o->smooth,
               "Batch solve after the per-frame one: windows of 120 frames refined at once with Ceres, joint accelerations "
               "penalised (smoother motion, about 270 frames/s per thread)");
  app.add_flag("--json", o->json, "Print the report summary as JSON");
  app.parse_complete_callback([o] {
    if (o->markerset.empty() && file_extension(o->skeleton) != ".osim")
      throw CLI::RequiredError("--markerset (needed unless --skeleton is an OpenSim .osim model, whose markers are used)");
  });
  return [o]() {
    for (const std::string* f : {&o->out, &o->report, &o->filled, &o->save_set}) {
      if (f->empty()) continue;
      const std::string e = file_extension(*f);
      const bool ok = f == &o->out ? (e == ".bvh" || e == ".glb" || e == ".gltf") : f == &o->filled ? e == ".trc" : e == ".json";
      if (!ok) throw InputError(*f, "output", "unsupported extension \"" + e + "\"");
    }
    const double mpu = parse_length_unit(o->units, "--skeleton-units");
    // Markers, in metres.
    auto load_metres = [](const std::string& path) {
      MarkerTrajectories m = load_markers(path);
      if (m.frame_count() == 0 || m.marker_count() == 0) throw InputError(path, "", "no marker data");
      return m;
    };
    // The markers' up axis: --marker-up, else what the file says (C3D), else y.
    auto up_of = [&](const MarkerTrajectories& m) { return !o->up.empty() ? o->up[0] : m.up_axis ? m.up_axis : 'y'; };
    const MarkerTrajectories metres = load_metres(o->markers);
    const char up = up_of(metres);
    const MarkerTrajectories markers = mocap::to_skeleton_frame(metres, mpu, up);
    // Skeleton.
    const std::string sext = file_extension(o->skeleton);
    BvhData layout;
    const bool bvh = sext == ".bvh";
    const bool osim = sext == ".osim";
    OsimModel osim_model;
    Scene scene = bvh    ? bvh_to_scene(layout = load_bvh(o->skeleton), "skeleton")
                  : osim ? osim_to_scene(osim_model = load_osim(o->skeleton), o->skeleton)
                         : load_scene(o->skeleton, o->load);
    scene.source = o->skeleton;
    const Skeleton& sk = scene.skeleton;
    mocap::MarkerSet set = o->markerset.empty() ? mocap::marker_set_from_osim(osim_model, sk, o->skeleton)
                                                : mocap::load_marker_set(o->markerset, sk);
    if (!o->ik_tasks.empty()) {
      const std::vector<std::string> unknown = mocap::apply_marker_weights(set, load_osim_marker_weights(o->ik_tasks));
      if (!unknown.empty()) {
        warn(o->ik_tasks + ": task(s) for " + name_list(unknown) + ", which the marker set lacks, are ignored");
      }
    }
    const std::vector<int> columns = mocap::bind_markers(set, markers, o->markers);
    nlohmann::ordered_json report;
    bool need_calibration = false;
    for (const auto& m : set.markers) need_calibration |= !m.offset;
    if (!o->calibrate.empty() || need_calibration || o->bone_scales || !o->calibration_trial.empty()) {
      // The frames calibration sees: the take's, or a separate trial's (its own up axis unless
      // --marker-up says, its own marker columns).
      const bool trial = !o->calibration_trial.empty();
      MarkerTrajectories trial_markers;
      std::vector<int> trial_columns;
      if (trial) {
        const MarkerTrajectories t = load_metres(o->calibration_trial);
        trial_markers = mocap::to_skeleton_frame(t, mpu, up_of(t));
        trial_columns = mocap::bind_markers(set, trial_markers, o->calibration_trial);
      }
      const MarkerTrajectories& cal_markers = trial ? trial_markers : markers;
      const std::vector<int>& cal_columns = trial ? trial_columns : columns;
      const std::string& cal_file = trial ? o->calibration_trial : o->markers;
      mocap::CalibrationOptions co;
      co.robust_scale = 0.02 / mpu;
      co.guess_sigma = o->placement_sigma / mpu;
      // --calibrate (or a calibration trial) on a set with offsets (a subject calibration)
      // refines them for this session.
      co.refine_known = !o->calibrate.empty() || trial;
      co.known_sigma = o->refine_sigma / mpu;
      co.marker_sigma = 0.005 / mpu;  // a good optical system's noise
      co.bone_scales = o->bone_scales;
      co.scale_sigma = o->scale_sigma;
      if (!o->calibrate.empty()) {
        const size_t colon = o->calibrate.find(':');
        int a = -1, b = -1;
        const char* s = o->calibrate.data();
        if (colon == std::string::npos || std::from_chars(s, s + colon, a).ec != std::errc() ||
            std::from_chars(s + colon + 1, s + o->calibrate.size(), b).ec != std::errc() || a < 0 || b < a)
          throw InputError("", "--calibrate", "\"" + o->calibrate + "\" is not FIRST:LAST with 0 <= FIRST <= LAST");
        if (a >= cal_markers.frame_count())
          throw InputError(cal_file, "--calibrate", "first frame past the file's " + std::to_string(cal_markers.frame_count()) + " frames");
        co.first_frame = a;
        co.last_frame = b;
      } else if (trial) {
        co.first_frame = 0;
        co.last_frame = cal_markers.frame_count() - 1;
      }
      mocap::CalibrationReport cr;
      mocap::Calibration cal = mocap::calibrate(sk, set, cal_columns, cal_markers, co, &cr);
      set = std::move(cal.set);
      report["calibration"] = {{"file", cal_file}, {"frames", cr.frames_used}, {"rms_before_m", cr.rms_before * mpu},
                               {"rms_after_m", cr.rms_after * mpu}, {"ceres", cr.ceres_summary}};
      if (o->bone_scales) {
        // The scaled bones replace the skeleton's everywhere downstream: the solve, the scene
        // written with --out and the BVH layout's offsets.
        nlohmann::ordered_json scales = nlohmann::ordered_json::object();
        std::string at_bound;
        for (int j = 0; j < sk.size(); ++j) {
          if (cal.bone_scales[j] != 1.0) scales[sk.names[j]] = cal.bone_scales[j];
          if ((cal.bone_scales[j] <= co.min_scale + 1e-9 || cal.bone_scales[j] >= co.max_scale - 1e-9) &&
              (sk.parents[j] < 0 || cal.bone_scales[sk.parents[j]] != cal.bone_scales[j]))
            at_bound += (at_bound.empty() ? "" : ", ") + sk.names[j];
        }
        // A scale at its bound is the frames failing to measure the segment, not a measurement.
        if (!at_bound.empty()) {
          std::ostringstream msg;
          msg << cal_file << ": --bone-scales: the scale of " << at_bound << " reached its bound (" << co.min_scale << " or "
              << co.max_scale << "); give the markers' offsets or a --calibration-trial that moves those joints";
          warn(msg.str());
        }
        report["calibration"]["bone_scales"] = scales;
        scene.skeleton = std::move(cal.skeleton);
        for (int j = 0; j < sk.size(); ++j) {
          const int node = j < static_cast<int>(scene.node_of_joint.size()) ? scene.node_of_joint[j] : -1;
          if (node >= 0) scene.nodes[node].local.translation = sk.rest[j].translation;
          if (bvh) layout.joints[j].offset = sk.rest[j].translation.cast<double>();
        }
      }
    }
    mocap::TrackerOptions to;
    // 0 (no robust loss): a scale far beyond any residual, and iterations to converge without
    // the reweighting's help.
    to.robust_scale = o->robust_scale > 0 ? o->robust_scale / mpu : 1e3 / mpu;
    if (o->robust_scale == 0) to.iterations = 10;
    mocap::Tracker tracker(sk, set, columns, to);
    const bool tty = isatty(STDERR_FILENO);
    const int nf = markers.frame_count();
    mocap::TakeOptions take_options;
    take_options.threads = o->threads;
    auto bar = [&](const char* what, int done, int every) {
      if (tty && (done % every == 0 || done == nf)) {
        const int w = 40, fill = w * done / nf;
        std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d frames", what, fill, "########################################", w - fill, "", done, nf);
        if (done == nf) std::fprintf(stderr, "\n");
      }
    };
    mocap::TakeResult take = mocap::track_take(tracker, markers, [&](int done) { bar("solving", done, 20); }, take_options);
    if (o->smooth) {
      mocap::SmootherOptions so = mocap::SmootherOptions::for_units(mpu);
      so.robust_scale = to.robust_scale;
      so.threads = o->threads;  // 0: every core
      mocap::SmootherReport sr;
      mocap::smooth_take(tracker, markers, take, so, &sr, [&](int done) { bar("smoothing", done, 1); });
      report["smoothing"] = {{"windows", sr.windows}, {"seconds", sr.seconds}, {"mean_rms_before_m", sr.rms_before * mpu},
                             {"mean_rms_after_m", sr.rms_after * mpu}};
    }
    // Outputs.
    if (!o->out.empty()) {
      Scene solved = scene;
      solved.clips = {take.clip};
      solved.clips[0].name = "solve";
      if (file_extension(o->out) == ".bvh") {
        BvhExportOptions bo;
        bo.fps = markers.rate;
        if (bvh) bo.layout = &layout;
        save_bvh(scene_to_bvh(solved, &solved.clips[0], bo), o->out);
      } else {
        save_gltf(solved, o->out);
      }
    }
    if (!o->filled.empty()) save_trc(mocap::filled_markers(tracker, take, metres, set, mpu, up), o->filled);
    if (!o->save_set.empty()) {
      const std::string text = mocap::format_marker_set(set);
      write_file_atomic(o->save_set, [&](std::ostream& out) { out << text; });
    }
    std::vector<double> rms, mx;
    std::vector<std::string> worst;
    std::vector<int> frames_over_4cm(set.markers.size(), 0);  // biomechanics practice: max marker error < 4 cm
    double rms_sum = 0, max_all = 0;
    for (const auto& fr : take.frames) {
      rms.push_back(fr.rms_error * mpu);
      mx.push_back(fr.max_error * mpu);
      worst.push_back(fr.worst_marker >= 0 ? set.markers[fr.worst_marker].name : "");
      if (fr.worst_marker >= 0 && fr.max_error * mpu >= 0.04) ++frames_over_4cm[fr.worst_marker];
      rms_sum += fr.rms_error * mpu;
      max_all = std::max(max_all, fr.max_error * mpu);
    }
    report["markers_file"] = o->markers;
    report["skeleton"] = o->skeleton;
    report["frames"] = nf;
    report["rate"] = markers.rate;
    report["solve_seconds"] = take.seconds;
    report["solve_frames_per_second"] = take.seconds > 0 ? nf / take.seconds : 0.0;
    report["mean_rms_error_m"] = nf ? rms_sum / nf : 0.0;
    report["max_error_m_overall"] = max_all;
    nlohmann::ordered_json per_marker = nlohmann::ordered_json::array();
    for (size_t i = 0; i < set.markers.size(); ++i)
      per_marker.push_back({{"name", set.markers[i].name}, {"joint", set.markers[i].joint_name},
                            {"mean_error_m", take.marker_mean_error[i] * mpu}, {"missing_frames", take.marker_missing[i]},
                            {"frames_worst_over_4cm", frames_over_4cm[i]},
                            {"offset", {set.markers[i].offset->x(), set.markers[i].offset->y(), set.markers[i].offset->z()}}});
    report["markers"] = per_marker;
    if (!o->report.empty()) {
      nlohmann::ordered_json full = report;
      full["rms_error_m"] = rms;
      full["max_error_m"] = mx;
      full["max_error_marker"] = worst;
      const std::string text = json_text(full, 1, o->markers) + "\n";
      write_file_atomic(o->report, [&](std::ostream& out) { out << text; });
    }
    if (o->json) {
      print_json(report, 2, o->markers);
    } else {
      std::printf("solved %d frames at %.0f frames/s: marker RMS %.1f mm mean, max %.1f mm%s\n", nf,
                  report["solve_frames_per_second"].get<double>(), 1000 * report["mean_rms_error_m"].get<double>(), 1000 * max_all,
                  o->out.empty() ? "" : (", wrote " + o->out).c_str());
    }
    return 0;
  };
}

}  // namespace animkit::cli
