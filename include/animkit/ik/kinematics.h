#pragma once
// Forward kinematics, analytic Jacobians and configuration-space arithmetic over an ik::Model,
// with the per-solve buffers in ik::Workspace (Pinocchio's Data). A warm workspace makes
// every function here allocation-free.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "animkit/ik/model.h"
#include "animkit/ik/problem.h"

namespace animkit::ik {

struct Workspace {
  // Forward kinematics: world frame of every joint after its motion.
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> p;
  // Solver scratch (sized by prepare()).
  Eigen::MatrixXd J;  ///< rows × nv, weighted
  Eigen::VectorXd e;  ///< rows, weighted residual (target − current)
  Eigen::MatrixXd A;  ///< normal matrix, min(rows, nv)²
  Eigen::VectorXd b, g, dq, dq_free, q_trial, q_best, q_start, e_trial, scale;
  Eigen::LLT<Eigen::MatrixXd> llt;
  std::vector<unsigned char> locked, frozen;  ///< per tangent coordinate (frozen: per DLS column)
  // Damped least squares over the tangent coordinates that move an effector and are free:
  // `active` lists them (the columns of Jc), `dof_col` maps a coordinate to its column or -1.
  std::vector<int> active, dof_col;
  Eigen::VectorXd Jc;              ///< rows × active.size(), column-major (a compact, weighted Jacobian)
  Eigen::VectorXd dqc, gc, Jdq;    ///< per column: step, null-space pull; per row: J·dq
  std::vector<int> effector_rows;  ///< first residual row of each effector
  int rows = 0;
  // FABRIK / CCD scratch.
  std::vector<int> chain;
  std::vector<Eigen::Vector3d> points, points2;
  std::vector<double> lengths;
  std::vector<int> groups;

  /// Sizes the buffers for this model and problem (allocates only when they grow).
  void prepare(const Model& model, const Problem& problem);
};

/// World transforms of every joint for configuration q (size nq) into ws.R / ws.p.
void forward_kinematics(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q, Workspace& ws);

/// World position of an effector point / world rotation of its joint (after forward_kinematics).
inline Eigen::Vector3d effector_position(const Workspace& ws, const Effector& e) {
  return ws.p[e.joint] + ws.R[e.joint] * e.point;
}

/// World axis and position of tangent coordinate `v` (after forward_kinematics): the column of
/// the Jacobian of a point x is (axis × (x − origin), axis) for rotations and (axis, 0) for
/// translations (`rotational` = false).
void dof_axis(const Model& model, const Workspace& ws, int v, Eigen::Vector3d& axis, Eigen::Vector3d& origin,
              bool& rotational);

/// The 6×nv geometric Jacobian of a point fixed to `joint` (rows: linear velocity, angular
/// velocity; columns of joints not on its path are zero), after forward_kinematics.
void point_jacobian(const Model& model, const Workspace& ws, int joint, const Eigen::Vector3d& world_point,
                    Eigen::Ref<Eigen::MatrixXd> J);

/// q ⊕ dq: hinge/slide/translation add, ball q ← q·exp(dq). `out` may alias `q`.
void integrate(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q,
               const Eigen::Ref<const Eigen::VectorXd>& dq, Eigen::Ref<Eigen::VectorXd> out);

/// q1 ⊖ q0: the tangent vector with q0 ⊕ (q1 ⊖ q0) = q1.
void difference(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& q0,
                const Eigen::Ref<const Eigen::VectorXd>& q1, Eigen::Ref<Eigen::VectorXd> out);

/// Rotation vector (axis · angle, angle ∈ [0, π]) of a rotation matrix.
Eigen::Vector3d log_rotation(const Eigen::Matrix3d& R);

/// Residuals of every effector at the current FK into ws.e (weighted), the unweighted errors
/// into `errors`, and returns ½|e|² (without regularisation).
double effector_residuals(const Problem& problem, Workspace& ws, std::vector<EffectorError>& errors);

}  // namespace animkit::ik
