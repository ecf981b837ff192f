#pragma once
// One take from markers to motion, the whole pipeline: calibration of the marker offsets (and,
// if asked, of a length scale per bone) on the take or on a separate trial, the per-frame solve,
// the optional batch smoothing, and the statistics of the result. `animkit solve` is this call
// with its options parsed from the command line.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "animkit/io/bvh.h"
#include "animkit/core/markers.h"
#include "animkit/io/marker_set.h"
#include "animkit/mocap/joint_freedom.h"
#include "animkit/mocap/tracker.h"
#include "animkit/scene/scene.h"

namespace animkit::mocap {

/// Lengths in metres unless said otherwise (converted to the skeleton's unit inside).
struct SolveTakeOptions {
  /// The skeleton's length unit; 0: what its file declares (SolveTakeInput::declared_metres_per_unit),
  /// else estimated from the markers' height (mocap/units.h), with a warning.
  double metres_per_unit = 0;
  /// The markers' up axis, 'y' or 'z'; 0: the file's (C3D POINT:Y_SCREEN), else estimated.
  char marker_up = 0;

  /// Frames to calibrate on (0-based, inclusive; of the calibration trial when there is one).
  /// Unset: calibrate only when needed (a marker without an offset, bone scales, a trial) on
  /// the calibration's default frames (the trial: all of it).
  std::optional<std::pair<int, int>> calibrate_frames;
  double placement_sigma = 0.01;  ///< how far a marker with a guess may move from it (1 sigma; 0: no pull)
  double refine_sigma = 0.004;    ///< how far a given offset may move when calibrating refines it
  bool bone_scales = false;       ///< also fit a length scale per bone (a skeleton not the subject's own)
  double scale_sigma = 0.1;       ///< with bone_scales: the scales' pull towards 1, as a fraction

  double robust_scale = 0.02;  ///< a residual this large weighs half (Cauchy); 0: plain least squares
  bool smooth = false;         ///< batch-solve windows of frames after the per-frame solve
  int threads = 0;             ///< per-frame and batch solve (0: every core)
  bool fill_markers = false;   ///< also predict every marker at every frame (SolveTakeResult::filled)
};

/// What a take is solved from. The markers are in metres on the file's own axes, as
/// io::load_markers gives them.
struct SolveTakeInput {
  Scene scene;  ///< the character: its skeleton (rest pose) is solved
  MarkerSet set;
  MarkerTrajectories markers;
  std::string markers_file;  ///< named in errors and the report
  std::string skeleton_file;
  std::optional<MarkerTrajectories> calibration_trial;  ///< a static or range-of-motion trial of the same subject
  std::string calibration_file;
  /// A BVH skeleton's own layout (channels, offsets): its offsets follow fitted bone scales, so
  /// that a BVH written with it carries the scaled bones.
  BvhData* bvh_layout = nullptr;
  /// Metres per unit as the skeleton's file declares it (SkeletonSource::metres_per_unit: an
  /// ASF's :units, glTF's and OpenSim's metres); 0: it does not (BVH).
  double declared_metres_per_unit = 0;
  /// What each joint may do (skeleton_joint_freedoms: an ASF's dof); empty: ball joints.
  std::vector<JointFreedom> joints;
};

struct CalibrationSummary {
  bool ran = false;
  std::string file;  ///< the take or the calibration trial
  int frames = 0;
  double rms_before_m = 0, rms_after_m = 0;
  std::string ceres_summary;
  bool converged = true;  ///< Ceres ended by convergence (else warned)
  double seconds = 0;
  std::vector<std::string> joint_centres;  ///< the functional joint centres it held (names-only sets)
  bool fitted_bone_scales = false;
  std::vector<std::pair<std::string, double>> bone_scales;  ///< the joints whose scale is not 1
  std::vector<std::string> scales_at_bound;                 ///< segments whose scale reached its bound
};

struct SmoothingSummary {
  bool ran = false;
  int windows = 0, unconverged_windows = 0, rejected_windows = 0;
  double seconds = 0, mean_rms_before_m = 0, mean_rms_after_m = 0;
};

struct MarkerSummary {
  std::string name, joint;
  double mean_error_m = 0;
  int missing_frames = 0;
  int frames_worst_over_4cm = 0;  ///< frames where it is the worst marker, 4 cm or more off (biomechanics' limit)
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< in its joint's frame, skeleton units
};

struct SolveReport {
  std::string markers_file, skeleton_file;
  int frames = 0;
  double rate = 0;
  double metres_per_unit = 1;  ///< the skeleton's unit the solve used …
  std::string units_from;      ///< … "given", "the skeleton's file" or "estimated"
  std::string marker_up;       ///< the markers' up axis used …
  std::string up_from;         ///< … "given", "the marker file" or "estimated"
  double solve_seconds = 0, frames_per_second = 0;  ///< the per-frame solve alone
  /// The whole take: calibration, per-frame solve and smoothing.
  double total_seconds = 0, total_frames_per_second = 0;
  double mean_rms_error_m = 0, max_error_m = 0;
  CalibrationSummary calibration;
  SmoothingSummary smoothing;
  std::vector<MarkerSummary> markers;
  // Per frame.
  std::vector<double> rms_error_m, max_error_m_per_frame;
  std::vector<std::string> max_error_marker;
  /// The frames with the largest marker error, worst first (at most 5).
  std::vector<int> worst_frames;
};

struct SolveTakeResult {
  Scene scene;      ///< the input scene with fitted bone scales, the solved clip "solve" last (a glTF character keeps its own clips before it)
  MarkerSet set;    ///< as solved: calibrated offsets (save with format_marker_set to reuse)
  TakeResult take;  ///< the per-frame configurations and errors (skeleton units)
  SolveReport report;
  std::optional<MarkerTrajectories> filled;  ///< with fill_markers: metres, the input's axes, no gaps
};

/// `stage` is "calibrating" (steps: alternation rounds, then Ceres iterations), "solving" or
/// "smoothing" (frames); called from the calling thread only.
using SolveProgress = std::function<void(const char* stage, int frames_done, int frames)>;

/// Solves the take. InputError for markers the set cannot bind, frames out of range, and what
/// calibration or the tracker refuse; warnings (warn()) for bone scales at their bound.
SolveTakeResult solve_take(SolveTakeInput input, const SolveTakeOptions& options, const SolveProgress& progress = {});

/// One line for a person: frames, the whole take's wall time and rate (calibration and
/// smoothing included) beside the per-frame solve's, the marker error, the worst frame and
/// its marker, and the worst markers.
std::string solve_summary(const SolveReport& report);

/// The report as JSON text: the summary, and with `per_frame` the per-frame error arrays.
/// InputError (naming the markers file and the JSON path) if a number is not finite.
std::string solve_report_json(const SolveReport& report, bool per_frame, int indent = 2);

}  // namespace animkit::mocap
