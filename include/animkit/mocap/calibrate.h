#pragma once
// Marker calibration: every marker's offset in its joint's frame, estimated jointly with the
// poses of a range of frames (a T-pose or the first seconds of the take) as one sparse
// nonlinear least-squares problem (Ceres Solver), with a robust loss so that a mislabelled
// marker cannot ruin it. Started from alternating closed-form offsets and per-frame IK.
// Optionally with a length scale per bone (segment), for a skeleton that is not the subject's
// own: the functional joint centres (where a segment's markers turn about its parent's) and
// the spread of known markers then set the segments' sizes.
#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "animkit/clips/clip.h"
#include "animkit/core/markers.h"
#include "animkit/io/marker_set.h"
#include "animkit/mocap/tracker.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::mocap {

struct CalibrationOptions {
  /// Inclusive, 0-based. last_frame < 0: the max_frames frames from first_frame on that look
  /// least alike (diverse_frames: the take's range of motion); else the range evenly spaced.
  int first_frame = 0, last_frame = -1;
  int max_frames = 0;  ///< 0: 60, or 120 when some markers have neither offset nor guess
  int alternations = 6;                  ///< closed-form offsets ⇄ per-frame IK rounds before Ceres
  double robust_scale = 0.03;            ///< Cauchy loss scale, skeleton units
  bool refine_known = false;             ///< also refine offsets the marker set gives
  int max_iterations = 100;              ///< Ceres iterations
  double rotation_prior = 1e-3;          ///< weight of the pull of every rotation towards rest (fixes the twist gauge)
  /// Placement prior for markers with a `guess`: the offset is pulled towards it as a Gaussian
  /// of this standard deviation (skeleton units; 0: no pull, the guess only starts the
  /// search), against marker residuals of standard deviation `marker_sigma`. It settles what
  /// the frames cannot tell apart: a skeleton sliding inside its marker cloud when the
  /// segments turn little relative to each other.
  double guess_sigma = 0;
  /// With refine_known: the given offsets are pulled back towards themselves as a Gaussian of
  /// this standard deviation (skeleton units; 0: no pull), so a session's frames adjust a
  /// subject calibration rather than replace it.
  double known_sigma = 0;
  double marker_sigma = 0;  ///< expected marker noise, skeleton units (0: robust_scale / 2)
  /// Also estimate one length scale per bone (segment) that carries markers: it multiplies
  /// everything in the segment's joint frame — its children's translations and its markers'
  /// offsets — as OpenSim's scaling of a body does. Bounded to [min_scale, max_scale] and pulled towards 1
  /// as a Gaussian of `scale_sigma` (as one marker observation of σ marker_sigma): a
  /// segment the frames cannot measure (a leaf whose markers are all calibrated, a joint that
  /// barely turns) keeps its size.
  bool bone_scales = false;
  /// Without bone_scales: one length scale for the whole skeleton (its unit, when the markers'
  /// frame was only estimated), bounded and pulled as a bone scale.
  bool global_scale = false;
  double scale_sigma = 0.1;
  double min_scale = 0.5, max_scale = 2.0;
  /// For a set with markers that have neither offset nor guess (names and joints only): hold
  /// the skeleton at the functional joint centres (mocap/joint_centres.h) found on the
  /// calibration range (the whole take when last_frame < 0), each a pseudo-marker at its joint
  /// trusted as far as, and in the directions, the motion measured it (centre_weight scales it).
  bool joint_centres = true;
  /// How far the centroid of a segment's markers without offset or guess may lie from its
  /// bone's line (1 σ, skeleton units; 0: 1.5 × robust_scale; negative: no such prior). Markers
  /// sit on the skin around the bone; this settles a segment the data cannot turn (a forearm
  /// before an unmarked hand).
  double cloud_sigma = 0;
  double centre_weight = 0.3;
  std::vector<JointFreedom> joints;  ///< what each joint may do, as TrackerOptions::joints
  /// Called (from the calling thread) as the work goes: the alternation's rounds, then Ceres'
  /// iterations, out of `alternations + max_iterations`.
  std::function<void(int done, int total)> progress;
};

struct CalibrationReport {
  int frames_used = 0;
  double rms_before = 0, rms_after = 0;  ///< marker residual RMS over the calibration frames, skeleton units
  int ceres_iterations = 0;
  std::string ceres_summary;
  bool converged = true;  ///< Ceres ended by convergence (not its iteration or time limit)
  struct Centre {
    std::string joint;
    double rms = 0, spread = 0;  ///< its sphere fit's residual (skeleton units) and directions' spread
  };
  std::vector<Centre> joint_centres;  ///< the functional joint centres the calibration held
  int centre_residuals = 0;
};

struct Calibration {
  MarkerSet set;                    ///< every offset filled in, in the frames of the scaled skeleton's joints
  std::vector<double> bone_scales;  ///< per joint: its segment's length scale (1 unless estimated)
  Skeleton skeleton;                ///< the skeleton with those scales applied (scale_bones)
};

/// Calibrates `set` (every missing offset; the given ones too if asked) and, with
/// options.bone_scales, the skeleton's bone lengths. `markers` are in skeleton units and Y-up;
/// `columns` as from bind_markers().
Calibration calibrate(const Skeleton& skeleton, const MarkerSet& set, const std::vector<int>& columns,
                      const MarkerTrajectories& markers, const CalibrationOptions& options = {},
                      CalibrationReport* report = nullptr);

/// calibrate() for the offsets alone (options.bone_scales must be off: the offsets would
/// belong to a skeleton the caller does not get).
MarkerSet calibrate_markers(const Skeleton& skeleton, const MarkerSet& set, const std::vector<int>& columns,
                            const MarkerTrajectories& markers, const CalibrationOptions& options = {},
                            CalibrationReport* report = nullptr);

/// `skeleton` with each segment scaled: every joint's rest translation multiplied by its
/// parent's scale (scales has one per joint).
Skeleton scale_bones(const Skeleton& skeleton, const std::vector<double>& scales);

/// Offsets that best explain `markers` on frames [first, last] given a known motion of the
/// skeleton — e.g. another solver's solution of the same take, or a subject-calibration trial:
/// for a fixed motion the least-squares offset of a marker is the mean of R_jᵀ(observed − p_j)
/// over the frames where it is seen. Marker frame f is `motion` at start + f / `motion_rate`;
/// `motion_to_markers` maps the motion's world into the markers' (e.g. a heading difference).
/// Markers never seen keep what `set` gives.
MarkerSet fit_offsets_to_motion(const Skeleton& skeleton, const MarkerSet& set, const std::vector<int>& columns,
                                const MarkerTrajectories& markers, const Clip& motion, double motion_rate, int first,
                                int last, const Eigen::Isometry3d& motion_to_markers = Eigen::Isometry3d::Identity());

}  // namespace animkit::mocap
