#pragma once
// A whole marker take solved in an OpenSim model's own coordinates (`animkit solve
// --coordinates`): the model's markers bound to the take by name, OpenSim's IK task weights
// (marker and coordinate tasks), one ik::CoordinateIk solve per frame warm-started from the
// frame before, and the answer as an OpenSim motion (.mot: degrees for rotations, metres for
// translations) and as a clip on the model's skeleton, with a report per frame and per
// coordinate.
#include <functional>
#include <string>
#include <vector>

#include "animkit/core/markers.h"
#include "animkit/io/osim.h"
#include "animkit/io/storage.h"
#include "animkit/mocap/coordinate_smoother.h"
#include "animkit/scene/scene.h"

namespace animkit::mocap {

struct CoordinateTakeInput {
  OsimModel model;
  std::string model_file;
  MarkerTrajectories markers;  ///< metres, the file's axes (load_markers)
  std::string markers_file;
  /// OpenSim's marker task weights (load_osim_marker_weights; a task not applied weighs 0):
  /// model markers the take has without a task weigh 1, OpenSim's default weight.
  std::vector<std::pair<std::string, double>> marker_weights;
  std::vector<OsimCoordinateTask> coordinate_tasks;
  std::string tasks_file;
};

struct CoordinateTakeOptions {
  char marker_up = 0;  ///< 'y' or 'z'; 0: the file's, else estimated (OpenSim models are Y-up)
  int threads = 0;     ///< over consecutive chunks of the take; 0: every core
  bool smooth = false;  ///< then the batch solve over windows (coordinate_smoother.h), one chain
  CoordinateSmootherOptions smoother;
};

/// Per coordinate over the take, in the .mot's units (degrees or metres).
struct CoordinateStats {
  std::string name;
  bool rotational = true, locked = false, coupled = false;
  double mean = 0, min = 0, max = 0;
  int range_hits = 0;  ///< frames at a bound of a clamped range
};

struct CoordinateTakeReport {
  std::string markers_file, model_file, marker_up, up_from;
  int frames = 0, markers = 0;  ///< markers: model markers the take has, with a weight above 0
  double rate = 0;
  double seconds = 0, frames_per_second = 0;
  double mean_rms_error_m = 0, max_error_m = 0;
  int worst_frame = -1;
  std::string worst_marker;
  int unconverged_frames = 0;
  std::vector<double> rms_error_m, max_error_m_per_frame;
  std::vector<std::string> marker_names;  ///< the markers solved for
  std::vector<double> marker_rms_m;       ///< per marker over the frames it was seen
  std::vector<CoordinateStats> coordinates;
  bool smoothed = false;
  CoordinateSmootherReport smoothing;
};

struct CoordinateTakeResult {
  StorageTable motion;  ///< time + every model coordinate (degrees where rotational)
  Scene scene;          ///< the model's skeleton with the motion as its clip
  CoordinateTakeReport report;
};

using CoordinateProgress = std::function<void(int frames_done, int frames)>;

/// Throws InputError naming the files for a take that shares no weighed marker with the model or
/// a fit no model could make (mocap/units.h); coordinate tasks the model lacks are warned about
/// (listed) and ignored, as marker tasks are.
CoordinateTakeResult solve_coordinates_take(const CoordinateTakeInput& input, const CoordinateTakeOptions& options,
                                            const CoordinateProgress& progress = {});

/// The report as JSON (`per_frame`: the per-frame errors too), indented by `indent` (−1: one line).
std::string coordinate_report_json(const CoordinateTakeReport& report, bool per_frame, int indent = -1);
/// One line: frames, rate, marker RMS, the worst frame and marker, coordinates at their ranges.
std::string coordinate_summary(const CoordinateTakeReport& report);

}  // namespace animkit::mocap
