#pragma once
// Marker-driven inverse kinematics in a model's own generalized coordinates (OpenSim's IK
// problem): per frame, the free coordinates q minimise
//     Σ_markers w_m ‖x_m(q) − measured_m‖² + Σ_tasks w_c (q_c − target_c)²
// with clamped coordinates kept inside their ranges, locked ones at their defaults and coupled
// ones following their independent coordinates. Same model, same weights: the same optimum as
// OpenSim's InverseKinematicsTool. Levenberg–Marquardt with the analytic Jacobian through the
// transform-axis functions, bounds by projection and an active set.
//
//   CoordinateIk ik(skeleton, model, markers, tasks);
//   Eigen::VectorXd q = model.defaults();
//   for (int f = 0; f < take.frame_count(); ++f) ik.solve(take, f, q, result);  // warm-started
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "animkit/core/markers.h"
#include "animkit/skeleton/coordinate_model.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::ik {

/// A model marker: on `joint`, at `offset` in its frame, measured in column `column` of the take
/// (−1: not measured), weighed `weight` (0: left out).
struct CoordinateMarker {
  int joint = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  int column = -1;
  double weight = 1;
};

/// A coordinate pulled towards a value (OpenSim's IKCoordinateTask): radians or model units.
struct CoordinateTask {
  int coordinate = -1;
  double target = 0;
  double weight = 1;
};

struct CoordinateIkOptions {
  int max_iterations = 100;
  /// Converged when no free coordinate moves more than this in a step (radians, model units) …
  double step_tolerance = 1e-9;
  /// … or a step lowers the cost by less than this fraction of it.
  double cost_tolerance = 1e-8;
};

struct CoordinateIkResult {
  double rms = 0;        ///< of the measured, weighed markers' distances (unweighted), model units
  double max_error = 0;  ///< the largest of them
  int worst_marker = -1; ///< index into the markers
  int markers = 0;       ///< measured and weighed this frame
  int iterations = 0;
  bool converged = false;
  double cost = 0;  ///< the weighted objective at the answer
};

class CoordinateIk {
 public:
  /// Throws InputError (file "coordinate IK") for a marker on no joint, a task on no coordinate,
  /// a negative or non-finite weight, or a model that does not fit the skeleton.
  CoordinateIk(const Skeleton& skeleton, const CoordinateModel& model, std::vector<CoordinateMarker> markers,
               std::vector<CoordinateTask> tasks = {}, CoordinateIkOptions options = {});

  /// Solves one frame of `take`, starting from q (all model coordinates) and leaving the answer
  /// there (complete: locked and coupled coordinates set). Markers not seen in the frame are
  /// left out. Never returns NaN: a step that is not finite is refused.
  void solve(const MarkerTrajectories& take, int frame, Eigen::VectorXd& q, CoordinateIkResult& result);

  /// Model marker positions at q (complete() applied), one column per marker.
  Eigen::Matrix3Xd marker_positions(const Eigen::VectorXd& q);
  /// ∂(marker positions)/∂(free coordinates) at q: 3·markers × free(), the analytic Jacobian.
  Eigen::MatrixXd marker_jacobian(const Eigen::VectorXd& q);

  const std::vector<int>& free() const { return free_; }  ///< the model coordinates solved for
  const std::vector<CoordinateMarker>& markers() const { return markers_; }
  const std::vector<CoordinateTask>& tasks() const { return tasks_; }
  const CoordinateModel& model() const { return model_; }

 private:
  void forward(const Eigen::VectorXd& q);  // world_, positions_
  void jacobian(const Eigen::VectorXd& q);  // J_ over every marker
  Skeleton skeleton_;
  CoordinateModel model_;
  std::vector<CoordinateMarker> markers_;
  std::vector<CoordinateTask> tasks_;
  CoordinateIkOptions options_;
  std::vector<int> free_, free_index_;       // free coordinate k ↔ model coordinate
  std::vector<std::vector<char>> in_subtree_;  // [joint][marker]: the marker moves with the joint
  // Workspace.
  std::vector<Eigen::Isometry3d> local_, world_;
  Eigen::Matrix3Xd positions_;
  Eigen::MatrixXd J_, sensitivity_;  // sensitivity_: ∂q_model/∂q_free
  Eigen::MatrixXd ws_Jr_, ws_H_, ws_A_;
  Eigen::VectorXd ws_r_, ws_g_, ws_b_, ws_delta_, ws_trial_;
  Eigen::LDLT<Eigen::MatrixXd> ws_ldlt_;
  std::vector<char> ws_fixed_;
};

}  // namespace animkit::ik
