#pragma once
// What an IK solve is asked (Problem: effectors with targets and weights, a pull towards a
// reference pose, locked joints), how (SolveOptions) and what it achieved (Result). Every
// solver in solve.h takes the same four things.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace animkit::ik {

/// A point fixed in a joint's frame, pulled to a position, an orientation, or both.
struct Effector {
  int joint = -1;                                   ///< model joint index
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< in the joint's frame
  bool use_position = true;
  bool use_orientation = false;
  Eigen::Vector3d target_position = Eigen::Vector3d::Zero();               ///< world
  Eigen::Quaterniond target_orientation = Eigen::Quaterniond::Identity();  ///< world rotation of the joint's frame
  double position_weight = 1;
  double orientation_weight = 1;  ///< per radian; relative to position_weight per length unit
};

struct Problem {
  std::vector<Effector> effectors;
  /// Weight of the pull towards `reference` (Σ w·|q ⊖ q_ref|², tangent space): keeps redundant
  /// chains natural. 0 = none.
  double regularization = 0;
  Eigen::VectorXd reference;  ///< nq values; empty = the model's neutral (rest) pose
  std::vector<int> locked;    ///< joints held at their start value
};

enum class Solver : unsigned char { DampedLeastSquares, JacobianTranspose, GradientDescent, CCD, FABRIK, TwoBone };
const char* to_string(Solver s);
/// "dls", "jt", "gd", "ccd", "fabrik", "two-bone"; false if unknown.
bool parse_solver(const std::string& name, Solver& out);

struct SolveOptions {
  Solver solver = Solver::DampedLeastSquares;
  double position_tolerance = 1e-5;            ///< converged when every effector is within these
  double orientation_tolerance = 1e-4;         ///< rad
  int max_iterations = 100;                    ///< per attempt (DLS/JT/GD/CCD/FABRIK)
  int max_restarts = 0;                        ///< extra attempts from random configurations when stalled
  double time_budget_us = 0;                   ///< wall-clock budget for the whole solve, 0 = none
  std::uint64_t seed = 0x9E3779B97F4A7C15ull;  ///< restarts' random configurations (deterministic)
  // Damped least squares.
  double initial_damping = 1e-1;  ///< λ, relative to the mean diagonal of JᵀJ
  double min_damping = 1e-12, max_damping = 1e8;
  // Gradient descent / Jacobian transpose.
  double step_size = 0;  ///< 0 = adaptive (line search)
  // Two-bone.
  Eigen::Vector3d pole =
      Eigen::Vector3d::Zero();  ///< world point the middle joint bends towards; 0 = keep the current bend plane
};

enum class Status : unsigned char {
  Converged,    ///< every target met within tolerance
  Stalled,      ///< no further progress (local minimum, limits, iteration or time budget); best effort returned
  Unreachable,  ///< a target lies beyond the chain's reach; best effort (the chain pointing at it) returned
};
const char* to_string(Status s);

struct EffectorError {
  double position = 0;     ///< |target − achieved|, length units (0 if not used)
  double orientation = 0;  ///< rotation angle between target and achieved (0 if not used)
};

struct Result {
  Status status = Status::Stalled;
  int iterations = 0;  ///< over all attempts
  int restarts = 0;
  std::vector<EffectorError> errors;  ///< one per effector (resized, not reallocated, on reuse)
  double cost = 0;                    ///< final ½ Σ weighted squared residuals (+ regularisation)
};

}  // namespace animkit::ik
