#include "animkit/mocap/solve_take.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "animkit/core/error.h"
#include "animkit/core/json_output.h"
#include "animkit/core/text.h"
#include "animkit/mocap/batch_smoother.h"
#include "animkit/mocap/calibrate.h"
#include "animkit/mocap/units.h"

namespace animkit::mocap {

namespace {

// A calibration trial's up axis: given, its file's, or the take's.
char trial_up_axis(char given, const MarkerTrajectories& trial, char take_up) {
  return given ? given : trial.up_axis ? trial.up_axis : take_up;
}

void require_markers(const MarkerTrajectories& m, const std::string& file) {
  if (m.frame_count() == 0 || m.marker_count() == 0) throw InputError(file, "", "no marker data");
}

/// Calibrates `set` (and with bone_scales the skeleton of `scene`) on the take or the trial.
// With `refine_unit` (the skeleton's unit only estimated) also one length scale for the whole
// skeleton: its value is returned and the offsets are given back in the skeleton's own frames.
double calibrate_set(SolveTakeInput& in, const SolveTakeOptions& o, char given_up,
                     const MarkerTrajectories& take_markers, const std::vector<int>& take_columns,
                     CalibrationSummary& summary, const SolveProgress& progress, bool refine_unit) {
  const auto t0 = std::chrono::steady_clock::now();
  const double mpu = o.metres_per_unit;
  const bool trial = in.calibration_trial.has_value();
  MarkerTrajectories trial_markers;
  std::vector<int> trial_columns;
  if (trial) {
    require_markers(*in.calibration_trial, in.calibration_file);
    trial_markers =
        to_scene_frame(*in.calibration_trial, mpu, trial_up_axis(given_up, *in.calibration_trial, o.marker_up));
    trial_columns = bind_markers(in.set, trial_markers, in.calibration_file);
  }
  const MarkerTrajectories& markers = trial ? trial_markers : take_markers;
  const std::vector<int>& columns = trial ? trial_columns : take_columns;
  const std::string& file = trial ? in.calibration_file : in.markers_file;

  CalibrationOptions co;
  co.robust_scale = 0.02 / mpu;
  co.guess_sigma = o.placement_sigma / mpu;
  // Chosen frames (or a trial) on a set with offsets (a subject calibration) refine them for
  // this session.
  co.refine_known = o.calibrate_frames.has_value() || trial;
  co.known_sigma = o.refine_sigma / mpu;
  co.marker_sigma = 0.005 / mpu;  // a good optical system's noise
  co.bone_scales = o.bone_scales;
  co.global_scale = refine_unit && !o.bone_scales;
  co.joints = in.joints;
  if (progress) co.progress = [&](int done, int total) { progress("calibrating", done, total); };
  co.scale_sigma = o.scale_sigma;
  if (o.calibrate_frames) {
    const auto [a, b] = *o.calibrate_frames;
    if (a < 0 || b < a) throw InputError("", "--calibrate", "FIRST:LAST needs 0 <= FIRST <= LAST");
    if (a >= markers.frame_count())
      throw InputError(file, "--calibrate",
                       "first frame past the file's " + std::to_string(markers.frame_count()) + " frames");
    co.first_frame = a;
    co.last_frame = b;
  } else if (trial) {
    co.first_frame = 0;
    co.last_frame = markers.frame_count() - 1;
  }

  Skeleton& sk = in.scene.skeleton;
  CalibrationReport cr;
  Calibration cal = calibrate(sk, in.set, columns, markers, co, &cr);
  in.set = std::move(cal.set);
  const double unit_scale = co.global_scale ? cal.bone_scales[0] : 1.0;
  if (co.global_scale)  // offsets in the unscaled skeleton's frames, for the refined unit
    for (MarkerSpec& m : in.set.markers) *m.offset /= unit_scale;
  summary.ran = true;
  summary.file = file;
  summary.frames = cr.frames_used;
  summary.rms_before_m = cr.rms_before * mpu;
  summary.rms_after_m = cr.rms_after * mpu;
  summary.ceres_summary = cr.ceres_summary;
  summary.converged = cr.converged;
  for (const auto& c : cr.joint_centres) summary.joint_centres.push_back(c.joint);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // An offset from a solve that did not converge may be anywhere: say so where it shows —
  // unless the markers already fit within a good system's noise (an exact synthetic take runs
  // to the iteration limit gaining nothing that matters).
  if (!cr.converged && summary.rms_after_m > 0.005)
    warn(file + ": calibration stopped before converging (" + cr.ceres_summary +
         "): the offsets may be off; --calibrate a range where the joints turn, or more of the take");
  if (!o.bone_scales) return unit_scale;
  summary.fitted_bone_scales = true;
  for (int j = 0; j < sk.size(); ++j) {
    if (cal.bone_scales[j] != 1.0) summary.bone_scales.emplace_back(sk.names[j], cal.bone_scales[j]);
    // A segment's scale, not each joint's (children of a scaled joint share it).
    if ((cal.bone_scales[j] <= co.min_scale + 1e-9 || cal.bone_scales[j] >= co.max_scale - 1e-9) &&
        (sk.parents[j] < 0 || cal.bone_scales[sk.parents[j]] != cal.bone_scales[j]))
      summary.scales_at_bound.push_back(sk.names[j]);
  }
  // A scale at its bound is the frames failing to measure the segment, not a measurement.
  if (!summary.scales_at_bound.empty()) {
    std::ostringstream msg;
    msg << file << ": --bone-scales: the scale of " << name_list(summary.scales_at_bound) << " reached its bound ("
        << co.min_scale << " or " << co.max_scale
        << "); give the markers' offsets or a --calibration-trial that moves those joints";
    warn(msg.str());
  }
  // The scaled bones replace the skeleton's everywhere downstream: the solve, the scene's nodes
  // and the BVH layout's offsets.
  sk = std::move(cal.skeleton);
  for (int j = 0; j < sk.size(); ++j) {
    const int node = j < static_cast<int>(in.scene.node_of_joint.size()) ? in.scene.node_of_joint[j] : -1;
    if (node >= 0) in.scene.nodes[node].local.translation = sk.rest[j].translation;
    if (in.bvh_layout && j < static_cast<int>(in.bvh_layout->joints.size()))
      in.bvh_layout->joints[j].offset = sk.rest[j].translation.cast<double>();
  }
  return 1.0;
}

void summarise(const SolveTakeInput& in, const SolveTakeOptions& o, const MarkerTrajectories& markers,
               const TakeResult& take, SolveReport& r) {
  const double mpu = o.metres_per_unit;
  const MarkerSet& set = in.set;
  const int nf = markers.frame_count();
  r.markers_file = in.markers_file;
  r.skeleton_file = in.skeleton_file;
  r.frames = nf;
  r.rate = markers.rate;
  r.solve_seconds = take.seconds;
  r.frames_per_second = take.seconds > 0 ? nf / take.seconds : 0.0;
  std::vector<int> order(take.frames.size());
  for (size_t f = 0; f < order.size(); ++f) order[f] = static_cast<int>(f);
  const size_t worst = std::min<size_t>(5, order.size());
  std::partial_sort(order.begin(), order.begin() + worst, order.end(),
                    [&](int a, int b) { return take.frames[a].max_error > take.frames[b].max_error; });
  r.worst_frames.assign(order.begin(), order.begin() + worst);
  std::vector<int> over_4cm(set.markers.size(), 0);
  double rms_sum = 0;
  for (const FrameReport& fr : take.frames) {
    r.rms_error_m.push_back(fr.rms_error * mpu);
    r.max_error_m_per_frame.push_back(fr.max_error * mpu);
    r.max_error_marker.push_back(fr.worst_marker >= 0 ? set.markers[fr.worst_marker].name : "");
    if (fr.worst_marker >= 0 && fr.max_error * mpu >= 0.04) ++over_4cm[fr.worst_marker];
    rms_sum += fr.rms_error * mpu;
    r.max_error_m = std::max(r.max_error_m, fr.max_error * mpu);
  }
  r.mean_rms_error_m = nf ? rms_sum / nf : 0.0;
  for (size_t i = 0; i < set.markers.size(); ++i) {
    MarkerSummary m;
    m.name = set.markers[i].name;
    m.joint = set.markers[i].joint_name;
    m.mean_error_m = take.marker_mean_error[i] * mpu;
    m.missing_frames = take.marker_missing[i];
    m.frames_worst_over_4cm = over_4cm[i];
    m.offset = set.markers[i].offset.value_or(Eigen::Vector3d::Zero());
    r.markers.push_back(std::move(m));
  }
}

/// Markers whose coordinates overflow the solver's arithmetic leave non-finite errors: an error,
/// not a report of NaN (the clip itself is checked by the writers).
void require_finite(const SolveReport& r) {
  bool ok = std::isfinite(r.mean_rms_error_m) && std::isfinite(r.max_error_m) &&
            std::isfinite(r.calibration.rms_before_m) && std::isfinite(r.calibration.rms_after_m) &&
            std::isfinite(r.smoothing.mean_rms_before_m) && std::isfinite(r.smoothing.mean_rms_after_m);
  for (const MarkerSummary& m : r.markers) ok = ok && std::isfinite(m.mean_error_m) && m.offset.allFinite();
  for (const auto& [name, s] : r.calibration.bone_scales) ok = ok && std::isfinite(s);
  if (!ok)
    throw InputError(r.markers_file, "",
                     "the solve's errors are not finite (the input's numbers overflow); nothing was written");
}

}  // namespace

SolveTakeResult solve_take(SolveTakeInput in, const SolveTakeOptions& given, const SolveProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(given.metres_per_unit >= 0) || !std::isfinite(given.metres_per_unit))
    throw InputError("", "skeleton units", "metres per unit must be positive");
  require_markers(in.markers, in.markers_file);
  // The markers' frame against the skeleton's: given, declared by the skeleton's file, or
  // estimated (and said); from here on the options carry the values used.
  MarkerFrame frame = resolve_marker_frame(in.scene.skeleton, in.markers, given.metres_per_unit,
                                           in.declared_metres_per_unit, given.marker_up, in.markers_file);
  SolveTakeOptions o = given;
  o.metres_per_unit = frame.metres_per_unit;
  o.marker_up = frame.up;
  const char up = o.marker_up;
  MarkerTrajectories markers = to_scene_frame(in.markers, o.metres_per_unit, up);
  const std::vector<int> columns = bind_markers(in.set, markers, in.markers_file);

  SolveTakeResult out;
  // An estimated unit is refined by the calibration's fit (one scale for the whole skeleton)
  // when nothing in the set is placed in the skeleton's unit: offsets or guesses would hold
  // the scale where the estimate put it (CMU 01_01 on its BVH: names only 0.0613 from the
  // estimate's 0.0640, the true unit 0.0564; with the template's guesses 0.0708).
  bool refine_unit = frame.units_from == "estimated";
  for (const MarkerSpec& m : in.set.markers) refine_unit &= !m.offset && !m.guess;
  bool need_calibration =
      o.calibrate_frames.has_value() || o.bone_scales || in.calibration_trial.has_value() || refine_unit;
  for (const MarkerSpec& m : in.set.markers) need_calibration |= !m.offset;
  if (need_calibration) {
    const double s =
        calibrate_set(in, o, given.marker_up, markers, columns, out.report.calibration, progress, refine_unit);
    if (s != 1.0) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%.4g m per unit, estimated %.4g", o.metres_per_unit * s, o.metres_per_unit);
      warn(in.markers_file + ": the calibration's fit refines the skeleton's unit to " + buf);
      frame.metres_per_unit = o.metres_per_unit *= s;
      markers = to_scene_frame(in.markers, o.metres_per_unit, up);
    }
  }
  const double mpu = o.metres_per_unit;

  TrackerOptions to;
  // 0 (no robust loss): a scale far beyond any residual, and iterations to converge without the
  // reweighting's help.
  to.robust_scale = o.robust_scale > 0 ? o.robust_scale / mpu : 1e3 / mpu;
  if (o.robust_scale == 0) to.iterations = 10;
  to.joints = in.joints;
  Tracker tracker(in.scene.skeleton, in.set, columns, to);
  const int nf = markers.frame_count();
  TakeOptions take_options;
  take_options.threads = o.threads;
  out.take = track_take(
      tracker, markers,
      [&](int done) {
        if (progress) progress("solving", done, nf);
      },
      take_options);
  if (o.smooth) {
    SmootherOptions so = SmootherOptions::for_units(mpu);
    so.robust_scale = to.robust_scale;
    so.threads = o.threads;
    SmootherReport sr;
    smooth_take(tracker, markers, out.take, so, &sr, [&](int done) {
      if (progress) progress("smoothing", done, nf);
    });
    out.report.smoothing = {true,           sr.windows,         sr.unconverged_windows, sr.rejected_windows,
                            sr.seconds,     sr.rms_before * mpu, sr.rms_after * mpu};
    if (sr.unconverged_windows > 0 || sr.rejected_windows > 0)
      warn(in.markers_file + ": --smooth: " + std::to_string(sr.unconverged_windows) + " of " +
           std::to_string(sr.windows) + " windows stopped at the iteration limit, " +
           std::to_string(sr.rejected_windows) + " were refused (not finite) and keep the per-frame solve");
  }
  if (o.fill_markers) out.filled = filled_markers(tracker, out.take, in.markers, in.set, mpu, up);
  summarise(in, o, markers, out.take, out.report);
  out.report.metres_per_unit = frame.metres_per_unit;
  out.report.units_from = frame.units_from;
  out.report.marker_up = std::string(1, frame.up);
  out.report.up_from = frame.up_from;
  require_plausible_fit(in.scene.skeleton, frame, out.report.mean_rms_error_m, in.markers_file);
  out.report.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.report.total_frames_per_second = out.report.total_seconds > 0 ? nf / out.report.total_seconds : 0.0;
  require_finite(out.report);

  out.scene = std::move(in.scene);
  // A glTF character keeps its own clips beside the solved one (what it brought comes out); a
  // BVH skeleton's motion is only where its rest pose came from.
  if (!out.scene.gltf_source) out.scene.clips.clear();
  out.scene.clips.push_back(out.take.clip);
  out.scene.clips.back().name = "solve";
  // glTF animates no node given by a matrix: a node the solve moves (a character's root, even a
  // helper such as Z_UP) is written by its TRS (the same transform at rest).
  for (const Track& t : out.scene.clips.back().tracks)
    if (t.path != TrackPath::Weights && t.target >= 0 && t.target < out.scene.skeleton.size())
      out.scene.nodes[out.scene.node_of_joint[t.target]].matrix.reset();
  out.set = std::move(in.set);
  return out;
}

std::string solve_summary(const SolveReport& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "solved %d frames in %.1f s (%.0f frames/s", r.frames, r.total_seconds,
                r.total_frames_per_second);
  std::string line = buf;
  if (r.calibration.ran || r.smoothing.ran) {
    std::snprintf(buf, sizeof buf, " with %s%s%s; the per-frame solve %.0f frames/s", r.calibration.ran ? "calibration" : "",
                  r.calibration.ran && r.smoothing.ran ? " and " : "", r.smoothing.ran ? "smoothing" : "",
                  r.frames_per_second);
    line += buf;
  }
  std::snprintf(buf, sizeof buf, "): marker RMS %.1f mm mean, max %.1f mm", 1e3 * r.mean_rms_error_m, 1e3 * r.max_error_m);
  line += buf;
  if (!r.worst_frames.empty() && !r.max_error_marker[r.worst_frames[0]].empty())
    line += " at frame " + std::to_string(r.worst_frames[0]) + " (" + r.max_error_marker[r.worst_frames[0]] + ")";
  std::vector<const MarkerSummary*> markers;
  for (const MarkerSummary& m : r.markers) markers.push_back(&m);
  const size_t shown = std::min<size_t>(3, markers.size());
  std::partial_sort(markers.begin(), markers.begin() + shown, markers.end(),
                    [](const MarkerSummary* a, const MarkerSummary* b) { return a->mean_error_m > b->mean_error_m; });
  for (size_t k = 0; k < shown; ++k) {
    std::snprintf(buf, sizeof buf, "%s %s %.1f mm", k ? "," : "; worst markers", markers[k]->name.c_str(),
                  1e3 * markers[k]->mean_error_m);
    line += buf;
  }
  return line;
}

std::string solve_report_json(const SolveReport& r, bool per_frame, int indent) {
  nlohmann::ordered_json j;
  if (r.calibration.ran) {
    const CalibrationSummary& c = r.calibration;
    j["calibration"] = {{"file", c.file},
                        {"frames", c.frames},
                        {"rms_before_m", c.rms_before_m},
                        {"rms_after_m", c.rms_after_m},
                        {"ceres", c.ceres_summary},
                        {"converged", c.converged},
                        {"seconds", c.seconds},
                        {"joint_centres", c.joint_centres}};
    if (c.fitted_bone_scales) {
      nlohmann::ordered_json scales = nlohmann::ordered_json::object();
      for (const auto& [name, s] : c.bone_scales) scales[name] = s;
      j["calibration"]["bone_scales"] = scales;
    }
  }
  if (r.smoothing.ran)
    j["smoothing"] = {{"windows", r.smoothing.windows},
                      {"unconverged_windows", r.smoothing.unconverged_windows},
                      {"rejected_windows", r.smoothing.rejected_windows},
                      {"seconds", r.smoothing.seconds},
                      {"mean_rms_before_m", r.smoothing.mean_rms_before_m},
                      {"mean_rms_after_m", r.smoothing.mean_rms_after_m}};
  j["markers_file"] = r.markers_file;
  j["skeleton"] = r.skeleton_file;
  j["frames"] = r.frames;
  j["rate"] = r.rate;
  j["skeleton_metres_per_unit"] = r.metres_per_unit;
  j["units_from"] = r.units_from;
  j["marker_up"] = r.marker_up;
  j["up_from"] = r.up_from;
  j["solve_seconds"] = r.solve_seconds;
  j["solve_frames_per_second"] = r.frames_per_second;
  j["total_seconds"] = r.total_seconds;
  j["total_frames_per_second"] = r.total_frames_per_second;
  j["mean_rms_error_m"] = r.mean_rms_error_m;
  j["max_error_m_overall"] = r.max_error_m;
  nlohmann::ordered_json worst = nlohmann::ordered_json::array();
  for (int f : r.worst_frames)
    worst.push_back({{"frame", f}, {"max_error_m", r.max_error_m_per_frame[f]}, {"marker", r.max_error_marker[f]}});
  j["worst_frames"] = worst;
  nlohmann::ordered_json markers = nlohmann::ordered_json::array();
  for (const MarkerSummary& m : r.markers)
    markers.push_back({{"name", m.name},
                       {"joint", m.joint},
                       {"mean_error_m", m.mean_error_m},
                       {"missing_frames", m.missing_frames},
                       {"frames_worst_over_4cm", m.frames_worst_over_4cm},
                       {"offset", {m.offset.x(), m.offset.y(), m.offset.z()}}});
  j["markers"] = markers;
  if (per_frame) {
    j["rms_error_m"] = r.rms_error_m;
    j["max_error_m"] = r.max_error_m_per_frame;
    j["max_error_marker"] = r.max_error_marker;
  }
  return detail::finite_json_text(j, indent, r.markers_file);
}

}  // namespace animkit::mocap
