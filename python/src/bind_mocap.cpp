// animkit.markers (C3D/TRC trajectories as numpy views) and animkit.mocap.solve: `animkit solve`
// with its options as keyword arguments.
#include <chrono>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/load.h"
#include "animkit/io/marker_set.h"
#include "animkit/io/osim.h"
#include "animkit/io/trc.h"
#include "animkit/io/storage.h"
#include "animkit/mocap/coordinate_take.h"
#include "animkit/mocap/solve_take.h"
#include "common.h"

namespace animkit::python {
namespace {

// The CLI's --skeleton-units: m, cm, mm, in or a number of metres per unit; None: not given.
double length_unit(const py::object& u) {
  if (u.is_none()) return 0;  // the skeleton file's declared unit, else estimated
  if (py::isinstance<py::str>(u)) {
    const std::string s = u.cast<std::string>();
    if (const double v = metres_per_unit(s); v > 0) return v;
    throw InputError("", "skeleton_units", "\"" + s + "\" is neither m, cm, mm nor in (or give metres per unit)");
  }
  const double v = u.cast<double>();
  if (!(v > 0) || !std::isfinite(v)) throw InputError("", "skeleton_units", "must be a positive number of metres");
  return v;
}

MarkerTrajectories markers_arg(const py::object& o, std::string& file, const char* option) {
  if (py::isinstance<MarkerTrajectories>(o)) {
    file = "<markers>";
    return o.cast<const MarkerTrajectories&>();
  }
  file = py::str(o).cast<std::string>();
  py::gil_scoped_release release;
  return load_markers(file, option);
}

// What both solves return: the scene with its clip, the per-frame errors (metres), the report.
py::dict solve_dict(const std::shared_ptr<Scene>& scene, const std::vector<double>& rms_m,
                    const std::vector<double>& max_m, const std::string& report_json) {
  const auto n = static_cast<py::ssize_t>(rms_m.size());
  py::array_t<double> rms(n), max(n);
  std::copy(rms_m.begin(), rms_m.end(), rms.mutable_data());
  std::copy(max_m.begin(), max_m.end(), max.mutable_data());
  py::dict d;
  d["scene"] = scene;
  d["clip"] = scene->clips.empty() ? py::object(py::none()) : py::object(py::str(scene->clips.back().name));
  d["rms_error"] = rms;
  d["max_error"] = max;
  d["report"] = py::module_::import("json").attr("loads")(report_json);
  return d;
}

// An .osim skeleton in its own coordinates (`animkit solve` on a model without --ball-joints).
py::dict solve_coordinates(const py::object& markers, const std::string& model, const std::string& marker_up,
                           int threads, const std::string& ik_tasks, bool smooth) {
  mocap::CoordinateTakeInput in;
  mocap::CoordinateTakeOptions co;
  co.marker_up = marker_up.empty() ? 0 : marker_up[0];
  co.threads = threads;
  co.smooth = smooth;
  in.model_file = model;
  {
    py::gil_scoped_release release;
    in.model = load_osim(model);
    if (!ik_tasks.empty()) {
      in.marker_weights = load_osim_marker_weights(ik_tasks);
      in.coordinate_tasks = load_osim_coordinate_tasks(ik_tasks);
      in.tasks_file = ik_tasks;
    }
  }
  in.markers = markers_arg(markers, in.markers_file, "markers");
  auto last = std::chrono::steady_clock::now();
  const mocap::CoordinateProgress progress = [&last](int, int) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(100)) return;
    last = now;
    py::gil_scoped_acquire acquire;
    check_signals();
  };
  auto result = std::make_shared<mocap::CoordinateTakeResult>();
  std::string report_json, mot;
  {
    py::gil_scoped_release release;
    *result = mocap::solve_coordinates_take(in, co, progress);
    report_json = mocap::coordinate_report_json(result->report, false);
    mot = storage_text(result->motion);
  }
  flush_warnings();
  const mocap::CoordinateTakeReport& rep = result->report;
  const auto n = static_cast<py::ssize_t>(rep.rms_error_m.size());
  auto scene = std::make_shared<Scene>(std::move(result->scene));
  py::dict d = solve_dict(scene, rep.rms_error_m, rep.max_error_m_per_frame, report_json);
  d["max_error_marker"] = py::none();
  d["markerset"] = py::none();
  d["filled"] = py::none();
  const StorageTable& t = result->motion;
  const auto nc = static_cast<py::ssize_t>(t.labels.size());
  py::array_t<double> q({n, nc});
  for (py::ssize_t f = 0; f < n; ++f)
    for (py::ssize_t c = 0; c < nc; ++c) q.mutable_data()[f * nc + c] = t.values(f, c);
  d["configurations"] = q;
  d["coordinate_names"] = t.labels;
  d["mot"] = mot;
  return d;
}

py::dict solve(const py::object& markers, const py::object& skeleton, const py::object& markerset,
               const py::object& skeleton_units, const std::string& marker_up, const py::object& calibrate,
               const py::object& calibration_trial, double placement_prior, double refine_prior, bool bone_scales,
               double scale_prior, const py::object& robust_scale_arg, int threads, bool smooth,
               const std::string& ik_tasks, bool fill_markers, bool ball_joints) {
  if (!marker_up.empty() && marker_up != "y" && marker_up != "z")
    throw InputError("", "marker_up", "must be \"y\" or \"z\"");
  if (threads < 0) throw InputError("", "threads", "must be 0 (every core) or more");
  const bool osim = py::isinstance<py::str>(skeleton) && file_extension(skeleton.cast<std::string>()) == ".osim";
  if (ball_joints && !osim) throw InputError("", "ball_joints", "is for an OpenSim model (.osim) as the skeleton");
  if (osim && !ball_joints) {
    for (const auto& [given, name] : {std::pair{!markerset.is_none(), "markerset"}, {!skeleton_units.is_none(), "skeleton_units"},
                                      {!calibrate.is_none(), "calibrate"}, {!calibration_trial.is_none(), "calibration_trial"},
                                      {bone_scales, "bone_scales"}, {fill_markers, "fill_markers"}})
      if (given)
        throw InputError("", name, "solves on a ball joint per body: pass ball_joints=True (an .osim skeleton is solved "
                                   "in the model's own coordinates, with its own markers)");
    if (!robust_scale_arg.is_none() && robust_scale_arg.cast<double>() != 0)
      throw InputError("", "robust_scale", "the model's coordinates are solved by plain least squares (0 only)");
    return solve_coordinates(markers, skeleton.cast<std::string>(), marker_up, threads, ik_tasks, smooth);
  }
  const double robust_scale = robust_scale_arg.is_none() ? 0.02 : robust_scale_arg.cast<double>();
  mocap::SolveTakeOptions so;
  so.metres_per_unit = length_unit(skeleton_units);
  if (!marker_up.empty() && marker_up != "y" && marker_up != "z")
    throw InputError("", "marker_up", "must be \"y\" or \"z\"");
  so.marker_up = marker_up.empty() ? 0 : marker_up[0];
  if (!calibrate.is_none()) {
    const auto r = calibrate.cast<std::pair<int, int>>();
    if (r.first < 0 || r.second < r.first) throw InputError("", "calibrate", "must be (first, last) with 0 <= first <= last");
    so.calibrate_frames = r;
  }
  for (const auto& [v, name] : {std::pair{placement_prior, "placement_prior"}, {refine_prior, "refine_prior"},
                                {robust_scale, "robust_scale"}})
    if (!(v >= 0) || !std::isfinite(v)) throw InputError("", name, "must be a non-negative number of metres");
  if (!(scale_prior > 0) || !std::isfinite(scale_prior)) throw InputError("", "scale_prior", "must be positive");
  if (threads < 0) throw InputError("", "threads", "must be 0 (every core) or more");
  so.placement_sigma = placement_prior;
  so.refine_sigma = refine_prior;
  so.bone_scales = bone_scales;
  so.scale_sigma = scale_prior;
  so.robust_scale = robust_scale;
  so.smooth = smooth;
  so.threads = threads;
  so.fill_markers = fill_markers;

  mocap::SolveTakeInput in;
  std::optional<BvhData> bvh;
  if (py::isinstance<Scene>(skeleton)) {
    const Scene& s = skeleton.cast<const Scene&>();
    in.scene = s;
    in.skeleton_file = s.source;
    // A scene read from a file has the unit the file declares (a BVH none: then estimated).
    if (!s.source.empty()) in.declared_metres_per_unit = declared_metres_per_unit(s.source);
    if (markerset.is_none()) throw InputError(s.source, "markerset", "a marker set is needed (only an .osim model has its own)");
    in.set = load_marker_set(py::str(markerset).cast<std::string>(), in.scene.skeleton);
  } else {
    in.skeleton_file = py::str(skeleton).cast<std::string>();
    SkeletonSource src;
    {
      py::gil_scoped_release release;
      src = load_skeleton_source(in.skeleton_file);
    }
    if (markerset.is_none()) {
      if (!src.osim)
        throw InputError(in.skeleton_file, "markerset", "a marker set is needed (only an .osim model has its own)");
      in.set = marker_set_from_osim(*src.osim, src.scene.skeleton, in.skeleton_file);
    } else {
      in.set = load_marker_set(py::str(markerset).cast<std::string>(), src.scene.skeleton);
    }
    in.joints = mocap::skeleton_joint_freedoms(src);
    in.declared_metres_per_unit = src.metres_per_unit;
    in.scene = std::move(src.scene);
    bvh = std::move(src.bvh);
  }
  if (!ik_tasks.empty()) {
    const std::vector<std::string> unknown = apply_marker_weights(in.set, load_osim_marker_weights(ik_tasks));
    for (const std::string& u : unknown) warn(ik_tasks + ": a task for " + u + ", which the marker set lacks, is ignored");
  }
  in.markers = markers_arg(markers, in.markers_file, "markers");
  if (!calibration_trial.is_none())
    in.calibration_trial = markers_arg(calibration_trial, in.calibration_file, "calibration_trial");
  if (bvh) in.bvh_layout = &*bvh;

  // Ctrl-C: the progress callback (on this thread) looks for a signal a few times a second and
  // unwinds the solve; the other threads finish their chunk (a fraction of a second).
  auto last = std::chrono::steady_clock::now();
  const mocap::SolveProgress progress = [&last](const char*, int, int) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(100)) return;
    last = now;
    py::gil_scoped_acquire acquire;
    check_signals();
  };
  auto result = std::make_shared<mocap::SolveTakeResult>();
  std::string report_json;
  {
    py::gil_scoped_release release;
    *result = mocap::solve_take(std::move(in), so, progress);
    report_json = mocap::solve_report_json(result->report, false);
  }
  flush_warnings();
  const mocap::SolveReport& rep = result->report;
  const auto n = static_cast<py::ssize_t>(rep.rms_error_m.size());
  auto scene = std::make_shared<Scene>(std::move(result->scene));
  py::dict d = solve_dict(scene, rep.rms_error_m, rep.max_error_m_per_frame, report_json);
  d["max_error_marker"] = rep.max_error_marker;
  d["markerset"] = format_marker_set(result->set);
  d["filled"] = result->filled ? py::object(py::cast(std::make_shared<MarkerTrajectories>(std::move(*result->filled))))
                               : py::object(py::none());
  const auto nq = result->take.configurations.empty() ? 0 : result->take.configurations[0].size();
  py::array_t<double> q({n, static_cast<py::ssize_t>(nq)});
  for (py::ssize_t f = 0; f < n && f < static_cast<py::ssize_t>(result->take.configurations.size()); ++f)
    std::copy(result->take.configurations[f].data(), result->take.configurations[f].data() + nq,
              q.mutable_data() + f * nq);
  d["configurations"] = q;
  return d;
}

}  // namespace

void bind_mocap(py::module_& parent) {
  py::module_ mk = parent.def_submodule("markers", "Optical marker trajectories (C3D, TRC)");
  py::class_<MarkerTrajectories, MarkersPtr>(mk, "Markers",
                                             "Trajectories in metres on the file's own axes; gaps are NaN and "
                                             "valid[f, m] False")
      .def(py::init([](std::vector<std::string> names, double rate,
                       const py::array_t<double, py::array::c_style | py::array::forcecast>& positions,
                       const py::object& valid, int first_frame, const std::string& units) {
             if (positions.ndim() != 3 || positions.shape(2) != 3 ||
                 positions.shape(1) != static_cast<py::ssize_t>(names.size()))
               throw InputError("", "positions", "must be (F, M, 3) with M = the number of names");
             if (!(rate > 0) || !std::isfinite(rate)) throw InputError("", "rate", "must be a positive frame rate");
             auto m = std::make_shared<MarkerTrajectories>();
             const py::ssize_t nf = positions.shape(0), nm = positions.shape(1);
             m->names = std::move(names);
             m->rate = rate;
             m->first_frame = first_frame;
             m->source_units = units;
             m->positions.resize(nf, 3 * nm);
             m->valid.resize(nf, nm);
             py::array_t<bool, py::array::c_style | py::array::forcecast> v;
             if (!valid.is_none()) {
               v = valid.cast<py::array_t<bool, py::array::c_style | py::array::forcecast>>();
               if (v.ndim() != 2 || v.shape(0) != nf || v.shape(1) != nm)
                 throw InputError("", "valid", "must be (F, M) like positions");
             }
             for (py::ssize_t f = 0; f < nf; ++f)
               for (py::ssize_t k = 0; k < nm; ++k) {
                 const double* p = positions.data() + 3 * (f * nm + k);
                 const bool ok = (valid.is_none() ? true : v.data()[f * nm + k]) && std::isfinite(p[0]) &&
                                 std::isfinite(p[1]) && std::isfinite(p[2]);
                 m->valid(f, k) = ok;
                 for (int c = 0; c < 3; ++c) m->positions(f, 3 * k + c) = ok ? p[c] : NAN;
               }
             return m;
           }),
           py::arg("names"), py::arg("rate"), py::arg("positions"), py::arg("valid") = py::none(),
           py::arg("first_frame") = 1, py::arg("units") = "m")
      .def_readonly("names", &MarkerTrajectories::names)
      .def_readonly("rate", &MarkerTrajectories::rate)
      .def_readonly("first_frame", &MarkerTrajectories::first_frame)
      .def_readonly("source_units", &MarkerTrajectories::source_units)
      .def_property_readonly("up_axis",
                             [](const MarkerTrajectories& m) { return m.up_axis ? std::string(1, m.up_axis) : ""; })
      .def_property_readonly(
          "positions",
          [](const MarkersPtr& m) {
            // Eigen's column-major frames × (3·markers): element (f, k, c) at f + F·(3k + c).
            const py::ssize_t nf = m->frame_count(), d = sizeof(double);
            return view<double>(m->positions.data(), {nf, py::ssize_t(m->marker_count()), 3}, {d, 3 * nf * d, nf * d},
                                py::cast(m));
          },
          "(F, M, 3) float64 metres (a read-only view; NaN in gaps)")
      .def_property_readonly(
          "valid",
          [](const MarkersPtr& m) {
            const py::ssize_t nf = m->frame_count();
            return view<bool>(m->valid.data(), {nf, py::ssize_t(m->marker_count())}, {1, nf}, py::cast(m));
          },
          "(F, M) bool")
      .def("__repr__", [](const MarkerTrajectories& m) {
        return "<animkit.markers.Markers " + std::to_string(m.marker_count()) + " markers, " +
               std::to_string(m.frame_count()) + " frames at " + std::to_string(m.rate) + " Hz>";
      });
  mk.def("load", [](const std::string& path) {
    MarkersPtr m;
    {
      py::gil_scoped_release release;
      m = std::make_shared<MarkerTrajectories>(load_markers(path));
    }
    flush_warnings();
    return m;
  }, py::arg("path"), "Reads .c3d or .trc: names, rate, (F, M, 3) positions in metres, (F, M) validity");
  mk.def("save", [](const std::string& path, const MarkerTrajectories& m) {
    if (file_extension(path) != ".trc") throw InputError(path, "path", "markers are written as .trc");
    py::gil_scoped_release release;
    save_trc(m, path);
  }, py::arg("path"), py::arg("markers"), "Writes a .trc file (millimetres)");

  py::module_ mc = parent.def_submodule("mocap", "Motion capture: a skeleton's motion solved from markers");
  mc.def("solve", &solve, py::arg("markers"), py::arg("skeleton"), py::arg("markerset") = py::none(), py::kw_only(),
         py::arg("skeleton_units") = py::none(), py::arg("marker_up") = "", py::arg("calibrate") = py::none(),
         py::arg("calibration_trial") = py::none(), py::arg("placement_prior") = 0.01,
         py::arg("refine_prior") = 0.004, py::arg("bone_scales") = false, py::arg("scale_prior") = 0.1,
         py::arg("robust_scale") = py::none(), py::arg("threads") = 0, py::arg("smooth") = false,
         py::arg("ik_tasks") = "", py::arg("fill_markers") = false, py::arg("ball_joints") = false,
         "`animkit solve` as a call: markers (a path or Markers), skeleton (a path, or a Scene with a markerset), "
         "markerset (a path; None for an .osim model's own markers) and the CLI's options. Returns {scene (with "
         "the solved clip), clip, rms_error (F,) and max_error (F,) metres, max_error_marker, report (dict), "
         "markerset (JSON text as solved), filled (Markers or None), configurations (F, nq)}. An .osim path is "
         "solved in the model's own coordinates unless ball_joints=True: then configurations is (F, coordinates) "
         "in the .mot's units (degrees, metres), with coordinate_names and mot (the .mot text).");
}

}  // namespace animkit::python
