#include "animkit/mocap/coordinate_take.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "animkit/core/error.h"
#include "animkit/mocap/coordinate_smoother.h"
#include "animkit/core/text.h"
#include "animkit/ik/coordinate_ik.h"
#include "animkit/mocap/units.h"
#include "../core/parallel.h"

namespace animkit::mocap {

CoordinateTakeResult solve_coordinates_take(const CoordinateTakeInput& in, const CoordinateTakeOptions& o,
                                            const CoordinateProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  CoordinateTakeResult out;
  Scene scene = osim_to_scene(in.model, in.model_file);
  const Skeleton& sk = scene.skeleton;
  const CoordinateModel cm = osim_coordinate_model(in.model, sk, in.model_file);
  // OpenSim models are in metres (its specification); the markers' up axis as given, declared
  // or estimated, said when estimated.
  const MarkerFrame frame = resolve_marker_frame(sk, in.markers, 0, 1.0, o.marker_up, in.markers_file);
  const MarkerTrajectories m = to_scene_frame(in.markers, 1.0, frame.up);

  std::map<std::string, double> weight;
  for (const auto& [name, w] : in.marker_weights) weight[name] = w;
  std::vector<ik::CoordinateMarker> markers;
  CoordinateTakeReport& r = out.report;
  for (const OsimMarkerPlacement& p : osim_marker_placements(in.model, sk, in.model_file)) {
    ik::CoordinateMarker cmk;
    cmk.joint = p.joint;
    cmk.offset = p.offset;
    cmk.column = m.find(p.name);
    cmk.weight = weight.count(p.name) ? weight[p.name] : 1.0;
    if (cmk.column < 0 || cmk.weight <= 0) continue;
    markers.push_back(cmk);
    r.marker_names.push_back(p.name);
  }
  if (markers.empty())
    throw InputError(in.markers_file, "", "no marker of the take is one of " + in.model_file + "'s with a weight above 0");
  std::vector<ik::CoordinateTask> tasks;
  std::vector<std::string> unknown;
  for (const OsimCoordinateTask& t : in.coordinate_tasks) {
    const int c = cm.find(t.name);
    if (c < 0) {
      unknown.push_back(t.name);
      continue;
    }
    if (t.weight > 0) tasks.push_back({c, t.default_value ? cm.coordinates[c].default_value : t.value, t.weight});
  }
  if (!unknown.empty())
    warn(in.tasks_file + ": coordinate task(s) for " + name_list(unknown) + ", which " + in.model_file +
         " lacks, are ignored");

  const int nf = m.frame_count(), nc = static_cast<int>(cm.coordinates.size());
  Eigen::MatrixXd q_all(nf, nc);
  std::vector<ik::CoordinateIkResult> results(nf);
  std::atomic<int> done{0};
  // Consecutive chunks, each warm-started frame by frame from the model's defaults at its first.
  parallel_ranges(static_cast<size_t>(nf), o.threads, 120, [&](size_t b, size_t e) {
    ik::CoordinateIk solver(sk, cm, markers, tasks);
    Eigen::VectorXd q = cm.defaults();
    const bool reporter = b == 0;
    for (size_t f = b; f < e; ++f) {
      solver.solve(m, static_cast<int>(f), q, results[f]);
      q_all.row(static_cast<Eigen::Index>(f)) = q.transpose();
      const int d = ++done;
      if (reporter && progress && (d % 32 == 0 || d == nf)) progress(d, nf);
    }
  });
  if (progress) progress(nf, nf);
  if (o.smooth) {
    CoordinateTakeReport& r0 = out.report;
    ik::CoordinateIk solver(sk, cm, markers, tasks);
    smooth_coordinates(solver, m, q_all, results, o.smoother, &r0.smoothing);
    r0.smoothed = true;
    if (r0.smoothing.unconverged_windows)
      warn(in.markers_file + ": " + std::to_string(r0.smoothing.unconverged_windows) + " of " +
           std::to_string(r0.smoothing.windows) + " smoothing windows stopped at the iteration limit");
    if (r0.smoothing.rejected_windows)
      warn(in.markers_file + ": " + std::to_string(r0.smoothing.rejected_windows) +
           " smoothing windows were refused (not finite); their frames keep the per-frame solve");
  }

  // The motion: .mot's units (degrees for rotations).
  StorageTable& mot = out.motion;
  mot.name = "Coordinates";
  mot.in_degrees = true;
  for (const Coordinate& c : cm.coordinates) mot.labels.push_back(c.name);
  mot.values.resize(nf, nc);
  for (int f = 0; f < nf; ++f) {
    mot.times.push_back(f / m.rate);
    for (int c = 0; c < nc; ++c) mot.values(f, c) = q_all(f, c) * (cm.coordinates[c].rotational ? 180 / M_PI : 1.0);
  }
  scene.clips.push_back(osim_motion_clip(in.model, sk, mot, in.markers_file, in.model_file));
  scene.clips.back().name = "solved";
  scene.clips.back().sample_period = 1.0 / m.rate;

  // The report.
  r.markers_file = in.markers_file;
  r.model_file = in.model_file;
  r.marker_up = std::string(1, frame.up);
  r.up_from = frame.up_from;
  r.frames = nf;
  r.rate = m.rate;
  r.markers = static_cast<int>(markers.size());
  std::vector<double> marker_sq(markers.size(), 0.0);
  std::vector<int> marker_n(markers.size(), 0);
  ik::CoordinateIk solver(sk, cm, markers, tasks);
  for (int f = 0; f < nf; ++f) {
    const ik::CoordinateIkResult& res = results[f];
    r.rms_error_m.push_back(res.rms);
    r.max_error_m_per_frame.push_back(res.max_error);
    r.mean_rms_error_m += res.rms / std::max(1, nf);
    r.unconverged_frames += !res.converged && !r.smoothed;
    if (res.max_error > r.max_error_m) {
      r.max_error_m = res.max_error, r.worst_frame = f;
      r.worst_marker = res.worst_marker >= 0 ? r.marker_names[res.worst_marker] : "";
    }
    const Eigen::Matrix3Xd at = solver.marker_positions(q_all.row(f).transpose());
    for (size_t k = 0; k < markers.size(); ++k)
      if (m.valid(f, markers[k].column))
        marker_sq[k] += (at.col(static_cast<Eigen::Index>(k)) - m.at(f, markers[k].column)).squaredNorm(), ++marker_n[k];
  }
  for (size_t k = 0; k < markers.size(); ++k) r.marker_rms_m.push_back(marker_n[k] ? std::sqrt(marker_sq[k] / marker_n[k]) : 0.0);
  for (int c = 0; c < nc; ++c) {
    const Coordinate& co = cm.coordinates[c];
    CoordinateStats s;
    s.name = co.name;
    s.rotational = co.rotational;
    s.locked = co.locked;
    s.coupled = co.independent >= 0;
    const Eigen::VectorXd v = mot.values.col(c);
    s.mean = nf ? v.mean() : 0;
    s.min = nf ? v.minCoeff() : 0;
    s.max = nf ? v.maxCoeff() : 0;
    if (co.clamped && co.free()) {
      const double tol = 1e-9 * std::max(1.0, co.max - co.min);
      for (int f = 0; f < nf; ++f) s.range_hits += q_all(f, c) <= co.min + tol || q_all(f, c) >= co.max - tol;
    }
    r.coordinates.push_back(std::move(s));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.frames_per_second = r.seconds > 0 ? nf / r.seconds : 0;
  require_plausible_fit(sk, frame, r.mean_rms_error_m, in.markers_file);
  out.scene = std::move(scene);
  return out;
}

std::string coordinate_report_json(const CoordinateTakeReport& r, bool per_frame, int indent) {
  nlohmann::ordered_json j;
  j["markers_file"] = r.markers_file;
  j["model_file"] = r.model_file;
  j["solved_in"] = "the model's coordinates";
  j["frames"] = r.frames;
  j["rate"] = r.rate;
  j["marker_up"] = r.marker_up;
  j["up_from"] = r.up_from;
  j["markers"] = r.markers;
  j["seconds"] = r.seconds;
  j["frames_per_second"] = r.frames_per_second;
  j["mean_rms_error_m"] = r.mean_rms_error_m;
  j["max_error_m_overall"] = r.max_error_m;
  j["worst_frame"] = r.worst_frame;
  j["worst_marker"] = r.worst_marker;
  j["unconverged_frames"] = r.unconverged_frames;
  nlohmann::ordered_json ms = nlohmann::ordered_json::array();
  for (size_t k = 0; k < r.marker_names.size(); ++k) ms.push_back({{"name", r.marker_names[k]}, {"rms_error_m", r.marker_rms_m[k]}});
  j["marker_errors"] = ms;
  nlohmann::ordered_json cs = nlohmann::ordered_json::array();
  for (const CoordinateStats& c : r.coordinates) {
    nlohmann::ordered_json x;
    x["name"] = c.name;
    x["unit"] = c.rotational ? "deg" : "m";
    if (c.locked) x["locked"] = true;
    if (c.coupled) x["coupled"] = true;
    x["mean"] = c.mean;
    x["min"] = c.min;
    x["max"] = c.max;
    x["range_hits"] = c.range_hits;
    cs.push_back(std::move(x));
  }
  j["coordinates"] = cs;
  if (r.smoothed)
    j["smoothing"] = {{"windows", r.smoothing.windows},
                      {"unconverged_windows", r.smoothing.unconverged_windows},
                      {"rejected_windows", r.smoothing.rejected_windows},
                      {"seconds", r.smoothing.seconds},
                      {"rms_before_m", r.smoothing.rms_before},
                      {"rms_after_m", r.smoothing.rms_after}};
  if (per_frame) {
    j["rms_error_m"] = r.rms_error_m;
    j["max_error_m"] = r.max_error_m_per_frame;
  }
  return j.dump(indent);
}

std::string coordinate_summary(const CoordinateTakeReport& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "solved %d frames in the model's %zu coordinates in %.2f s (%.0f frames/s): marker RMS %.1f mm mean, "
                "max %.1f mm",
                r.frames, r.coordinates.size(), r.seconds, r.frames_per_second, 1e3 * r.mean_rms_error_m,
                1e3 * r.max_error_m);
  std::string line = buf;
  if (r.worst_frame >= 0) line += " at frame " + std::to_string(r.worst_frame) + " (" + r.worst_marker + ")";
  std::vector<std::string> hits;
  for (const CoordinateStats& c : r.coordinates)
    if (c.range_hits) hits.push_back(c.name + " " + std::to_string(c.range_hits));
  if (!hits.empty()) line += "; at their ranges' ends (frames): " + name_list(hits, 5);
  if (r.unconverged_frames) line += "; " + std::to_string(r.unconverged_frames) + " frames did not converge";
  return line;
}

}  // namespace animkit::mocap
