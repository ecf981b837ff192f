// animkit solve MARKERS.(c3d|trc) --skeleton SKEL.(bvh|glb|gltf|osim|asf|amc) [--markerset MAP.json]
//   [--skeleton-units m|cm|mm|in|METRES_PER_UNIT] [--marker-up y|z] [--calibrate FIRST:LAST] [--calibration-trial
//   TRIAL.(c3d|trc)]
//   [--placement-prior METRES] [--refine-prior METRES] [--bone-scales [--scale-prior SIGMA]] [--threads N] [--smooth]
//   [--ik-tasks TASKS.xml] [--robust-scale METRES]
//   [--coordinates | --ball-joints] [--out MOTION.(bvh|glb|mot)] [--report REPORT.json] [--save-markerset SET.json] [--filled-markers OUT.trc] [--json]
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/text.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/io/load.h"
#include "animkit/io/osim.h"
#include "animkit/io/trc.h"
#include "animkit/io/marker_set.h"
#include "animkit/io/storage.h"
#include "animkit/mocap/coordinate_take.h"
#include "animkit/mocap/solve_take.h"
#include "cli_common.h"

namespace animkit::cli {

namespace {

struct SolveOpts {
    std::string markers, skeleton, markerset, ik_tasks, units, up, calibrate, calibration_trial, out, report,
                                                        filled, save_set;
    double placement_sigma = 0.01, refine_sigma = 0.004, robust_scale = 0.02, scale_sigma = 0.1;
    int threads = 0;
    bool json = false, smooth = false, bone_scales = false, coordinates = false, ball_joints = false;
    LoadOptions load;
};

// The solved scene's last clip as .bvh (at `rate`, in `layout`'s channels when the skeleton was
// a BVH) or as .glb/.gltf.
void save_motion(const Scene& scene, double rate, const BvhData* layout, const std::string& out) {
  if (file_extension(out) == ".bvh") {
    BvhExportOptions bo;
    bo.fps = rate;
    bo.layout = layout;
    save_bvh(scene_to_bvh(scene, &scene.clips.back(), bo), out);
  } else {
    save_gltf(scene, out);
  }
}

// --coordinates: the take in an OpenSim model's own coordinates (mocap/coordinate_take.h).
int solve_in_coordinates(const SolveOpts& o) {
  mocap::CoordinateTakeInput in;
  in.model = load_osim(o.skeleton);
  in.model_file = o.skeleton;
  if (!o.ik_tasks.empty()) {
    in.marker_weights = load_osim_marker_weights(o.ik_tasks);
    in.coordinate_tasks = load_osim_coordinate_tasks(o.ik_tasks);
    in.tasks_file = o.ik_tasks;
  }
  in.markers = load_markers(o.markers);
  in.markers_file = o.markers;
  mocap::CoordinateTakeOptions co;
  co.marker_up = o.up.empty() ? 0 : o.up[0];
  co.threads = o.threads;
  co.smooth = o.smooth;
  std::function<void(const char*, int, int)> bar = progress_bar("");
  const mocap::CoordinateTakeResult result =
      mocap::solve_coordinates_take(in, co, bar ? mocap::CoordinateProgress([&](int d, int n) { bar("solving", d, n); })
                                                : mocap::CoordinateProgress());
  if (!o.out.empty()) {
    if (file_extension(o.out) == ".mot")
      save_text(o.out, storage_text(result.motion));
    else
      save_motion(result.scene, result.report.rate, nullptr, o.out);
  }
  if (!o.report.empty()) save_text(o.report, mocap::coordinate_report_json(result.report, true, 1) + "\n");
  if (o.json)
    print_text(mocap::coordinate_report_json(result.report, false));
  else
    std::printf("%s%s\n", mocap::coordinate_summary(result.report).c_str(), o.out.empty() ? "" : ("; wrote " + o.out).c_str());
  return 0;
}

}  // namespace

Runner add_solve(CLI::App& app) {
  using Opts = SolveOpts;
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load, false);
  app.add_option("MARKERS", o->markers, "Marker trajectories (.c3d or .trc)")->required();
  app.add_option(
         "--skeleton", o->skeleton,
         "Skeleton to solve (.bvh, .glb, .gltf: its rest pose; .osim: an OpenSim 4 model, in its own coordinates "
         "unless --ball-joints; "
         ".asf/.amc: an Acclaim skeleton whose bones turn about their dof only, in the file's unit — CMU: "
         "--skeleton-units 0.0564444 — an .amc's found by --asf or beside it)")
      ->required();
  app.add_option(
      "--markerset", o->markerset,
      "Marker set JSON: marker → joint, offset, weight (default for an .osim skeleton: the model's own markers)");
  app.add_option("--ik-tasks", o->ik_tasks,
                 "OpenSim IK task set (Tasks_IK.xml or Setup_IK.xml): its marker weights replace the marker set's (not "
                 "applied: 0)");
  app.add_option("--skeleton-units", o->units,
                 "Skeleton length unit: m, cm, mm, in, or metres per unit (default: what the skeleton's file declares — "
                 "an ASF's :units, glTF's and OpenSim's metres — else estimated from the markers' height, and said)");
  app.add_option("--marker-up", o->up,
                 "Up axis of the markers (y or z; default from C3D POINT:Y_SCREEN, else the axis they stand tallest along)")
      ->check(CLI::IsMember({"y", "z"}));
  app.add_option("--calibrate", o->calibrate, "Calibrate marker offsets on frames FIRST:LAST (0-based, inclusive)");
  app.add_option(
      "--calibration-trial", o->calibration_trial,
      "Calibrate on this trial of the same subject (.c3d or .trc: a static pose or a range-of-motion take) instead of "
      "the take; --calibrate then names its frames (default: all of it)");
  app.add_option("--placement-prior", o->placement_sigma,
                 "Calibration: how far (metres, 1 sigma) a marker with a \"guess\" may move from it (0: no pull)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--refine-prior", o->refine_sigma,
                 "Calibration: how far (metres, 1 sigma) an offset the marker set gives may move when --calibrate "
                 "refines it (0: no pull)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_flag(
      "--bone-scales", o->bone_scales,
      "Calibration: also fit a length scale per bone, for a skeleton that is not the subject's own (calibrates on the "
      "first second unless --calibrate or --calibration-trial says otherwise); the solved motion carries the scaled "
      "bones");
  app.add_option("--scale-prior", o->scale_sigma,
                 "With --bone-scales: how far (1 sigma, as a fraction) a segment's scale may move from 1 against a 5 "
                 "mm marker residual")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--robust-scale", o->robust_scale,
                 "Metres: a marker residual this large weighs half (Cauchy loss); 0: plain weighted least squares, as "
                 "OpenSim's IK")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--threads", o->threads,
                 "Threads for the per-frame solve and the batch solve, over consecutive chunks of the take (default: "
                 "all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", o->out, "Write the solved motion (.bvh with the skeleton's layout, or .glb/.gltf)");
  app.add_option("--report", o->report, "Write a JSON report (errors per frame and per marker, speed)");
  app.add_option("--filled-markers", o->filled,
                 "Write the markers predicted by the solved skeleton, gaps filled (.trc)");
  app.add_option(
      "--save-markerset", o->save_set,
      "Write the marker set as solved (calibrated offsets; with --bone-scales for the skeleton --out writes), to solve "
      "further takes of the session without calibrating again (.json)");
  app.add_flag(
      "--smooth", o->smooth,
      "Batch solve after the per-frame one: windows of 120 frames refined at once with Ceres, joint accelerations "
      "penalised (smoother motion, about 270 frames/s per thread; in an .osim model's coordinates, their "
      "accelerations, one chain of windows)");
  app.add_flag("--coordinates", o->coordinates,
               "With an OpenSim .osim skeleton (the default there): solve in the model's own coordinates — its joints' "
               "axes, ranges, locks and couplers; OpenSim's IK problem, with --ik-tasks' marker and coordinate tasks; "
               "--out may be a .mot");
  app.add_flag("--ball-joints", o->ball_joints,
               "With an OpenSim .osim skeleton: a ball joint per body instead of the model's coordinates (for marker "
               "sets that are not the model's, calibration and --bone-scales)");
  app.add_flag("--json", o->json, "Print the report summary as JSON");
  app.parse_complete_callback([o, &app] {
    const bool osim = file_extension(o->skeleton) == ".osim";
    if (o->coordinates && !osim) throw CLI::ValidationError("--coordinates", "needs an OpenSim model (.osim) as --skeleton");
    if (o->ball_joints && !osim) throw CLI::ValidationError("--ball-joints", "is for an OpenSim model (.osim) as --skeleton");
    if (o->coordinates && o->ball_joints) throw CLI::ValidationError("--ball-joints", "and --coordinates exclude each other");
    o->coordinates = osim && !o->ball_joints;
    if (o->coordinates) {
      for (const char* opt : {"--markerset", "--calibrate", "--calibration-trial", "--bone-scales", "--save-markerset",
                              "--filled-markers", "--placement-prior", "--refine-prior", "--scale-prior",
                              "--skeleton-units"})
        if (app.count(opt))
          throw CLI::ValidationError(opt, "solves on a ball joint per body: add --ball-joints (an .osim skeleton is "
                                          "solved in the model's own coordinates, with its own markers, in metres)");
      if (app.count("--robust-scale") && o->robust_scale != 0)
        throw CLI::ValidationError("--robust-scale", "the model's coordinates are solved by OpenSim's plain least "
                                                     "squares (0 only; add --ball-joints for a robust loss)");
    }
    if (o->markerset.empty() && file_extension(o->skeleton) != ".osim")
      throw CLI::RequiredError(
          "--markerset (needed unless --skeleton is an OpenSim .osim model, whose markers are used)");
  });
  return [o]() {
    for (const std::string* f : {&o->out, &o->report, &o->filled, &o->save_set}) {
      if (f->empty()) continue;
      const std::string e = file_extension(*f);
      const bool ok = f == &o->out      ? (e == ".bvh" || e == ".glb" || e == ".gltf" || (o->coordinates && e == ".mot"))
                      : f == &o->filled ? e == ".trc"
                                        : e == ".json";
      if (!ok) throw InputError(*f, "output", "unsupported extension \"" + e + "\"");
    }
    if (o->coordinates) return solve_in_coordinates(*o);
    mocap::SolveTakeOptions so;
    so.metres_per_unit = o->units.empty() ? 0.0 : parse_length_unit(o->units, "--skeleton-units");
    so.marker_up = o->up.empty() ? 0 : o->up[0];
    if (!o->calibrate.empty()) so.calibrate_frames = parse_frame_range(o->calibrate, "--calibrate");
    so.placement_sigma = o->placement_sigma;
    so.refine_sigma = o->refine_sigma;
    so.bone_scales = o->bone_scales;
    so.scale_sigma = o->scale_sigma;
    so.robust_scale = o->robust_scale;
    so.smooth = o->smooth;
    so.threads = o->threads;
    so.fill_markers = !o->filled.empty();

    SkeletonSource skeleton = load_skeleton_source(o->skeleton, o->load);
    mocap::SolveTakeInput in;
    in.set = o->markerset.empty() ? marker_set_from_osim(*skeleton.osim, skeleton.scene.skeleton, o->skeleton)
                                  : load_marker_set(o->markerset, skeleton.scene.skeleton);
    if (!o->ik_tasks.empty()) {
      const std::vector<std::string> unknown = apply_marker_weights(in.set, load_osim_marker_weights(o->ik_tasks));
      if (!unknown.empty())
        warn(o->ik_tasks + ": task(s) for " + name_list(unknown) + ", which the marker set lacks, are ignored");
    }
    in.joints = mocap::skeleton_joint_freedoms(skeleton);
    in.declared_metres_per_unit = skeleton.metres_per_unit;
    in.scene = std::move(skeleton.scene);
    in.skeleton_file = o->skeleton;
    in.markers = load_markers(o->markers);
    in.markers_file = o->markers;
    if (!o->calibration_trial.empty()) {
      in.calibration_trial = load_markers(o->calibration_trial, "--calibration-trial");
      in.calibration_file = o->calibration_trial;
    }
    if (skeleton.bvh) in.bvh_layout = &*skeleton.bvh;
    const mocap::SolveTakeResult result = mocap::solve_take(std::move(in), so, progress_bar(""));

    if (!o->out.empty()) save_motion(result.scene, result.report.rate, skeleton.bvh ? &*skeleton.bvh : nullptr, o->out);
    if (result.filled) save_trc(*result.filled, o->filled);
    if (!o->save_set.empty()) save_text(o->save_set, format_marker_set(result.set));
    if (!o->report.empty()) save_text(o->report, mocap::solve_report_json(result.report, true, 1) + "\n");
    if (o->json) {
      print_text(mocap::solve_report_json(result.report, false));
    } else {
      std::printf("%s%s\n", mocap::solve_summary(result.report).c_str(), o->out.empty() ? "" : ("; wrote " + o->out).c_str());
    }
    return 0;
  };
}

}  // namespace animkit::cli
