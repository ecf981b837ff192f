#pragma once
// Joint limits: swing–twist decomposition, projection of a configuration onto its limits, and
// the check every solver's answer passes. Projection (not clipping after the fact) is what the
// solvers apply after each step, so no iterate ever leaves the feasible set.
#include <Eigen/Geometry>

#include "animkit/ik/model.h"

namespace animkit::ik {

/// q = swing · twist with twist about the unit `axis` and swing about an axis ⟂ `axis`.
/// At the singular case (a half-turn swing, twist undefined) twist is the identity.
void swing_twist(const Eigen::Quaterniond& q, const Eigen::Vector3d& axis, Eigen::Quaterniond& swing,
                 Eigen::Quaterniond& twist);

/// Signed twist angle in (−π, π] and swing angle in [0, π] of q about `axis`.
void swing_twist_angles(const Eigen::Quaterniond& q, const Eigen::Vector3d& axis, double& swing_angle,
                        double& twist_angle);

/// The ball rotation nearest (in the limit parametrisation) to q that respects `limits`.
Eigen::Quaterniond project_ball(const Eigen::Quaterniond& q, const BallLimits& limits);

/// True if the rotation satisfies the limits within `tol` (rad).
bool ball_within_limits(const Eigen::Quaterniond& q, const BallLimits& limits, double tol = 1e-9);

/// Projects every joint of q onto its limits (and renormalises quaternions) in place.
void project_to_limits(const Model& model, Eigen::Ref<Eigen::VectorXd> q);

/// True if every joint of q is inside its limits (within `tol`). `joint` gets the first joint
/// outside them (or -1).
bool within_limits(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q, double tol = 1e-9,
                   int* joint = nullptr);

}  // namespace animkit::ik
