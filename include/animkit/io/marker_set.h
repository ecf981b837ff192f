#pragma once
// A marker set: which joint each optical marker rides on, where (offset in the joint's frame,
// skeleton units) and how much it counts. JSON:
//   {"markers": [{"name": "LFWT", "joint": "LHipJoint", "offset": [x, y, z], "weight": 1.0}, ...]}
// `offset` may be omitted (then it is calibrated), `weight` defaults to 1. A marker to calibrate
// may carry `"guess": [x, y, z]`, where the placement template puts it: calibration starts
// there and is pulled towards it (mocap::CalibrationOptions::guess_sigma), as marker-placement
// priors do in production solvers.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "animkit/core/markers.h"
#include "animkit/io/osim.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit {

struct MarkerSpec {
  std::string name;
  std::string joint_name;
  int joint = -1;                         ///< skeleton joint index (resolved on load)
  std::optional<Eigen::Vector3d> offset;  ///< joint frame, skeleton units; none: calibrate
  std::optional<Eigen::Vector3d> guess;   ///< the template's placement, for calibration
  double weight = 1;
};

/// A marker's weight: 0 (left out of the fit) or from 1e-9 to 1e9 (beyond, it would make the
/// others' vanish beside it).
inline bool weight_in_range(double w) { return w == 0 || (w >= 1e-9 && w <= 1e9); }

struct MarkerSet {
  std::vector<MarkerSpec> markers;
  int find(const std::string& name) const;
};

/// Parses a marker-set JSON against a skeleton. A marker on an unknown joint, a duplicate
/// marker, a bad offset or a negative weight is an InputError naming the JSON path.
MarkerSet parse_marker_set(const std::string& json_text, const Skeleton& skeleton, const std::string& file);
MarkerSet load_marker_set(const std::string& path, const Skeleton& skeleton);
/// JSON text of a marker set (offsets written where known).
std::string format_marker_set(const MarkerSet& set);

/// Sets the weights of the named markers (e.g. an OpenSim IK task set's), scaled so that the
/// positive ones average 1: the solver's damping is tuned for weights near 1, and only their
/// ratios carry meaning (OpenSim's run from 1 to 50). Returns the names the set lacks.
std::vector<std::string> apply_marker_weights(MarkerSet& set,
                                              const std::vector<std::pair<std::string, double>>& weights);

/// The markers of an OpenSim model on its skeleton (io/osim: osim_to_scene), offsets known,
/// weights 1.
MarkerSet marker_set_from_osim(const OsimModel& model, const Skeleton& skeleton, const std::string& file);

/// Which trajectory column each marker of the set reads (-1: the file has no such marker).
/// Markers of the file the set does not name, and markers of the set the file lacks, are
/// reported once each as warnings; a set that matches nothing at all is an InputError.
std::vector<int> bind_markers(const MarkerSet& set, const MarkerTrajectories& trajectories, const std::string& file);

}  // namespace animkit
