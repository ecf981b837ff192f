#pragma once
// The batch solve in a model's own coordinates (`animkit solve --smooth` on an .osim): the
// per-frame answers refined over windows of frames at once, one sparse least-squares problem
// (Ceres) per window over the free coordinates of its frames — every seen marker of every frame
// weighed as in the per-frame solve, the coordinate tasks, and each coordinate's acceleration
// between consecutive frames — with clamped coordinates kept inside their ranges. It trades a
// little marker fit for motion without the per-frame solve's frame-to-frame jitter. The marker
// residuals' Jacobians are ik::CoordinateIk's analytic ones.
#include <Eigen/Core>
#include <vector>

#include "animkit/core/markers.h"
#include "animkit/ik/coordinate_ik.h"

namespace animkit::mocap {

struct CoordinateSmootherOptions {
  int window = 120;                  ///< frames per problem (the first two held from the window before)
  double marker_sigma = 0.005;       ///< expected marker noise, model units (metres)
  double angular_accel_sigma = 400;  ///< rotational coordinates' expected acceleration, rad/s²
  double linear_accel_sigma = 20;    ///< translational coordinates', model units/s²
  int max_iterations = 30;           ///< Ceres iterations per window
};

struct CoordinateSmootherReport {
  int windows = 0, unconverged_windows = 0, rejected_windows = 0;
  double seconds = 0;
  double rms_before = 0, rms_after = 0;  ///< mean over frames of the frame's marker RMS
};

/// Refines `q` (frames × every model coordinate, complete, as the per-frame solve left them) in
/// place; `results` get the frames' new marker errors. `ik` is the per-frame solver (its
/// markers, weights and coordinate tasks), `markers` the take in its frame and units. A window whose answer
/// is not finite is refused: its frames keep the per-frame solve.
void smooth_coordinates(ik::CoordinateIk& ik, const MarkerTrajectories& markers, Eigen::MatrixXd& q,
                        std::vector<ik::CoordinateIkResult>& results, const CoordinateSmootherOptions& options = {},
                        CoordinateSmootherReport* report = nullptr);

}  // namespace animkit::mocap
