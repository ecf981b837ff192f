#pragma once
// Full-body motion from marker trajectories, frame by frame: each frame is an IK problem (one
// position effector per visible marker, at its offset in its joint's frame) solved by the ik
// module's damped least squares over every joint rotation and the root translation, warm-started
// from the previous frame, with missing markers simply absent (weight 0), a robust loss by
// iteratively reweighted least squares (Cauchy weights), joint limits from the ik model, and an
// optional pull towards the previous frame's pose in the targets' null space (smoothness).
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "animkit/clips/clip.h"
#include "animkit/ik/model.h"
#include "animkit/ik/problem.h"
#include "animkit/ik/kinematics.h"
#include "animkit/core/markers.h"
#include "animkit/io/marker_set.h"
#include "animkit/mocap/joint_freedom.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::mocap {

struct TrackerOptions {
  int iterations = 3;  ///< LM iterations per frame (warm-started at capture rates: few are needed)
  int first_frame_iterations = 60;
  int robust_passes = 2;       ///< IRLS reweightings of the first frame (later frames reuse the last residuals)
  double robust_scale = 0.03;  ///< Cauchy scale in skeleton units: a residual this large weighs ½
  double smoothness = 0;       ///< null-space pull towards the previous frame (0 = none, ≤ 1)
  /// What each joint may do (per skeleton joint; empty: the root free, every other a ball), as
  /// the skeleton says: an ASF bone turns about the axes of its dof (CMU's knees as hinges, its
  /// hip links not at all).
  std::vector<JointFreedom> joints;
};

struct FrameReport {
  double rms_error = 0, max_error = 0;  ///< over the frame's visible markers of weight > 0, skeleton units
  int worst_marker = -1;                ///< marker-set index of the max_error marker (-1: none visible)
  int visible = 0;
  int iterations = 0;
};

/// The immutable part of a solver (Pinocchio's Model): the skeleton, the marker set and its
/// file columns, the options, the IK model and the markers' effectors. Built once, shared (read
/// only) by every thread that solves frames of a take.
struct TrackerModel {
  /// Every marker must have an offset (calibrate first otherwise): InputError naming it.
  TrackerModel(const Skeleton& skeleton, const MarkerSet& set, std::vector<int> columns,
               const TrackerOptions& options = {});
  Skeleton skeleton;
  MarkerSet set;
  std::vector<int> columns;
  TrackerOptions options;
  ik::Model model;
  /// One effector per marker the take has (a column ≥ 0), weights 0 (TrackerData's copy gets the
  /// frame's): a marker absent from the file costs the per-frame solve nothing.
  ik::Problem problem;
  std::vector<int> marker_of_effector;  ///< effector → marker of the set
};

/// The per-thread part (Pinocchio's Data): the frame's targets and weights, the IK workspace and
/// result, the visibility and the last residuals that the robust weights use.
struct TrackerData {
  explicit TrackerData(const TrackerModel& model);
  ik::Problem problem;
  ik::Workspace ws;
  ik::Result result;
  std::vector<char> visible;            ///< per marker of the set, at the last solved frame
  std::vector<double> robust_residual;  ///< per effector: its last residual (IRLS weights)
  std::vector<int> effector_of_marker;  ///< marker → effector, -1 for markers the take lacks
};

/// Solves `frame` of `markers` (skeleton units, Y-up), starting from `q` (the previous frame's
/// answer, or anything for the first frame when `first` is true: then the root is first aligned
/// rigidly to the markers). q holds the answer on return; never NaN.
FrameReport solve_frame(const TrackerModel& model, TrackerData& data, const MarkerTrajectories& markers, int frame,
                        Eigen::VectorXd& q, bool first);
/// Marker positions predicted by configuration q (skeleton units), one per marker of the set.
void predict_markers(const TrackerModel& model, TrackerData& data, const Eigen::VectorXd& q,
                     std::vector<Eigen::Vector3d>& out);

/// A TrackerModel (shared) with one TrackerData: construct once, then solve frames in order.
/// Copies share the model and own their buffers.
class Tracker {
 public:
  Tracker(const Skeleton& skeleton, const MarkerSet& set, std::vector<int> columns, const TrackerOptions& options = {});
  explicit Tracker(std::shared_ptr<const TrackerModel> model);

  FrameReport solve_frame(const MarkerTrajectories& markers, int frame, Eigen::VectorXd& q, bool first) {
    return mocap::solve_frame(*shared_, data_, markers, frame, q, first);
  }
  void predict(const Eigen::VectorXd& q, std::vector<Eigen::Vector3d>& out) {
    predict_markers(*shared_, data_, q, out);
  }

  /// Residual of each marker of the set at the last solved frame, and whether it was visible.
  double last_error(size_t marker) const {
    const int k = data_.effector_of_marker[marker];
    return k >= 0 && data_.result.errors.size() > size_t(k) ? data_.result.errors[size_t(k)].position : 0.0;
  }
  bool last_visible(size_t marker) const { return data_.visible[marker] != 0; }
  size_t marker_count() const { return shared_->set.markers.size(); }
  const MarkerSet& marker_set() const { return shared_->set; }
  const std::vector<int>& columns() const { return shared_->columns; }

  const ik::Model& model() const { return shared_->model; }
  const Skeleton& skeleton() const { return shared_->skeleton; }
  const std::shared_ptr<const TrackerModel>& shared_model() const { return shared_; }
  /// Local transforms of configuration q (rest translations except the root's).
  void pose(const Eigen::VectorXd& q, std::vector<Transform>& locals) const;

 private:
  std::shared_ptr<const TrackerModel> shared_;
  TrackerData data_;
};

struct TakeResult {
  Clip clip;  ///< one key per marker frame, LINEAR
  std::vector<FrameReport> frames;
  std::vector<double> marker_mean_error;  ///< per marker of the set (visible frames only)
  std::vector<int> marker_missing;        ///< frames where the marker was not visible
  std::vector<Eigen::VectorXd> configurations;
  double seconds = 0;  ///< wall time of the solve
};

struct TakeOptions {
  /// Threads (0: every hardware thread); the take is cut into that many consecutive chunks,
  /// each solved in order with warm starts by its own TrackerData over the shared TrackerModel. 1: one pass over the
  /// whole take. Takes shorter than 4 lead-ins per chunk use fewer.
  int threads = 1;
  /// Frames solved before a chunk's first frame (from a cold start) and thrown away, so that the
  /// chunk starts warm: at capture rates the solve has converged to the sequential answer by then.
  int lead_in = 60;
};

/// Solves every frame in order (warm starts), `progress` (if set) called with frames done
/// (from the calling thread only).
TakeResult track_take(Tracker& tracker, const MarkerTrajectories& markers,
                      const std::function<void(int)>& progress = {}, const TakeOptions& options = {});

/// Recomputes a take's frame reports, per-marker statistics and clip from its configurations
/// (after something refined them, e.g. smooth_take).
void refresh_take(Tracker& tracker, const MarkerTrajectories& markers, TakeResult& take);

/// Marker trajectories predicted from a solved take (every frame valid), in metres and the
/// markers' original up axis, for writing the gap-filled markers.
MarkerTrajectories filled_markers(Tracker& tracker, const TakeResult& take, const MarkerTrajectories& original_metres,
                                  const MarkerSet& set, double metres_per_unit, char up);

}  // namespace animkit::mocap
