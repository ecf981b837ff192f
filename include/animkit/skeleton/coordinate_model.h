#pragma once
// A skeleton moved by generalized coordinates, as biomechanical models are (OpenSim's joints):
// each joint's local transform is a function of a few named scalar coordinates — rotations
// about given axes and translations along given axes, each driven by one coordinate through a
// scalar function (linear, constant, spline, ...). A knee is one coordinate whose rotation is
// linear in it and whose translations follow splines of it; an ankle a hinge about an oblique
// axis. The model is static (Pinocchio's Model); evaluation writes into the caller's buffers.
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

namespace animkit {

/// y = f(q): the scalar functions OpenSim drives transform axes and couplers with. Cubic
/// splines are stored as per-knot polynomial coefficients and extrapolated linearly with their
/// end slopes outside the knots (as OpenSim's SimmSpline does).
struct CoordinateFunction {
  enum class Kind { Linear, Cubic, Polynomial };
  Kind kind = Kind::Linear;
  double slope = 1, intercept = 0;         ///< Linear: slope · q + intercept
  std::vector<double> x, a, b, c, d;       ///< Cubic: on [x_i, x_i+1], a + b·h + c·h² + d·h³, h = q − x_i
  std::vector<double> coefficients;        ///< Polynomial: highest power first (OpenSim's order)
  double scale = 1;                        ///< a multiplier over all of it (OpenSim's MultiplierFunction)

  double value(double q) const;
  double derivative(double q) const;

  static CoordinateFunction identity() { return {}; }
  static CoordinateFunction constant(double v);
  static CoordinateFunction linear(double slope, double intercept);
  /// OpenSim's SimmSpline: the cubic spline of Forsythe, Malcolm & Moler (end third
  /// derivatives from the cubics through the four end points; 2 points: a line, 3: a parabola's
  /// end conditions). x strictly increasing, at least 2 points.
  static CoordinateFunction simm_spline(const std::vector<double>& x, const std::vector<double>& y);
  /// Natural cubic spline (second derivative 0 at both ends; OpenSim's NaturalCubicSpline).
  static CoordinateFunction natural_spline(const std::vector<double>& x, const std::vector<double>& y);
  /// Straight lines between the points (OpenSim's PiecewiseLinearFunction), extended by the end
  /// segments' slopes.
  static CoordinateFunction piecewise_linear(const std::vector<double>& x, const std::vector<double>& y);
  static CoordinateFunction polynomial(std::vector<double> highest_first);
};

/// One transform axis of a joint: a rotation about `axis` by f(q) radians, or a translation
/// along it by f(q) (model units); `coordinate` −1: f(0), a constant.
struct CoordinateAxis {
  bool rotation = true;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, in the joint's parent frame F
  int coordinate = -1;
  CoordinateFunction function;
};

struct Coordinate {
  std::string name;
  int joint = -1;  ///< the skeleton joint whose axes it drives first
  double default_value = 0;
  double min = -std::numeric_limits<double>::infinity(), max = std::numeric_limits<double>::infinity();
  bool clamped = false;  ///< the solve keeps it within [min, max]
  bool locked = false;   ///< held at default_value
  bool rotational = true;  ///< radians (degrees in a .mot with inDegrees=yes); else a length
  /// A coupled coordinate (OpenSim's CoordinateCouplerConstraint): value = coupling(q[independent]).
  int independent = -1;
  CoordinateFunction coupling;
  bool free() const { return !locked && independent < 0; }
};

/// Per skeleton joint: local = before · T(translations) · R(rotations in order) · after, where
/// the translations add up along their axes and the rotations compose body-fixed in the order
/// given (OpenSim's SpatialTransform: X_FM = [R1·R2·R3 | Σ t_k], F = before, M = after⁻¹).
struct CoordinateJoint {
  Eigen::Isometry3d before = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d after = Eigen::Isometry3d::Identity();
  std::vector<CoordinateAxis> axes;
};

struct CoordinateModel {
  std::vector<Coordinate> coordinates;
  std::vector<CoordinateJoint> joints;  ///< one per skeleton joint, parents first
  std::vector<int> coupling_order;      ///< coupled coordinates, each after its independent one

  int find(const std::string& name) const;
  Eigen::VectorXd defaults() const;
  /// Locked coordinates to their defaults, coupled ones from their independent coordinates.
  void complete(Eigen::VectorXd& q) const;
  /// Each joint's local transform at q (complete() applied first, to a copy).
  void local_transforms(const Eigen::VectorXd& q, std::vector<Eigen::Isometry3d>& out) const;
};

/// X_FM of one joint's axes at q (no before/after).
Eigen::Isometry3d coordinate_joint_motion(const CoordinateJoint& joint, const Eigen::VectorXd& q);

}  // namespace animkit
