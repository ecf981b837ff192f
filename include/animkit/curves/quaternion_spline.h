#pragma once
// C1 rotation tracks: a cubic on the unit-quaternion sphere over non-uniform knots, in the
// cumulative Bézier form of Kim, Kim and Shin (SIGGRAPH 1995). On segment i (h = t_{i+1} - t_i,
// u = (t - t_i) / h) with control rotations p0 = q_i, p1 = q_i exp(h w_i / 3),
// p2 = q_{i+1} exp(-h w_{i+1} / 3), p3 = q_{i+1}:
//   q(u) = p0 exp(b1(u) v1) exp(b2(u) v2) exp(b3(u) v3),   v_j = log(p_{j-1}^-1 p_j),
//   b1 = 1 - (1-u)^3, b2 = 3u^2 - 2u^3, b3 = u^3.
// Its body-frame angular velocity is w_i at t_i and w_{i+1} at t_{i+1} from both sides, so the
// track is C1. w_i defaults to the non-uniform Catmull-Rom rule of tangents.h applied to the
// body-frame velocities of the geodesics to the neighbouring keys. If all keys lie on one great
// circle at uniform angular speed, v1 = v2 = v3 and q(t) is exactly slerp.
//
// Conventions: log/exp map rotation vectors (angle × unit axis, radians), so q = exp(r)
// rotates by |r|. Angular velocities are body frame (dq/dt = q · (0, w/2)), in rad/s.
#include <Eigen/Geometry>
#include <cmath>
#include <span>
#include <vector>

#include "animkit/curves/knots.h"
#include "animkit/curves/quaternion.h"

namespace animkit::curves {

/// Rotation vector of q (shorter of q and -q, so |r| <= pi). Accurate near the identity, where
/// angle/|v| is replaced by its series. q need not be exactly unit.
template <class S>
Eigen::Matrix<S, 3, 1> quat_log(const Eigen::Quaternion<S>& q) {
  Eigen::Matrix<S, 3, 1> v = q.vec();
  S w = q.w();
  if (w < S(0)) v = -v, w = -w;
  const S n = v.norm();
  // 2 atan2(n, w) / n; for n << w the series 2/w (1 - x^2/3), x = n / w, avoids 0/0.
  if (n < S(1e-4) * w) {
    const S x2 = (n * n) / (w * w);
    return (S(2) / w * (S(1) - x2 / S(3))) * v;
  }
  return (S(2) * std::atan2(n, w) / n) * v;
}

/// Unit quaternion rotating by |r| about r / |r| (identity for r = 0).
template <class S>
Eigen::Quaternion<S> quat_exp(const Eigen::Matrix<S, 3, 1>& r) {
  const S a = r.norm();
  // sin and cos of the same argument, unconditionally, so the compiler emits one sincos.
  const S sn = std::sin(a / S(2)), cs = std::cos(a / S(2));
  // sin(a/2)/a, with its series near zero (relative error a^4/1920 < 1e-19 there).
  const S k = a < S(1e-4) ? S(0.5) - a * a / S(48) : sn / a;
  Eigen::Quaternion<S> q;
  q.w() = cs;
  q.vec() = k * r;
  return q;
}

/// Flips keys so that consecutive keys have a non-negative dot product (same rotations,
/// shortest arcs between neighbours).
template <class S>
void align_hemispheres(std::vector<Eigen::Quaternion<S>>& keys) {
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (keys[i - 1].coeffs().dot(keys[i].coeffs()) < S(0)) keys[i].coeffs() = -keys[i].coeffs();
}

/// Catmull-Rom-style body angular velocities at each key: the time-weighted average
/// (h_i v_{i-1} + h_{i-1} v_i) / (h_{i-1} + h_i) of the geodesic velocities
/// v_i = log(q_i^-1 q_{i+1}) / h_i; at the ends the single neighbouring v. Zero for one key.
std::vector<Eigen::Vector3d> catmull_rom_angular_velocities(const Eigen::VectorXd& times,
                                                            const std::vector<Eigen::Quaterniond>& keys);

/// A C1 rotation track through unit-quaternion keys. Outside the knot range it holds the end
/// key (zero angular velocity). Values are normalised; as quaternions they may come out as
/// -q for a key q (the same rotation), so compare rotations with |q1·q2|.
class QuaternionSpline {
 public:
  QuaternionSpline() = default;
  /// Keys are normalised and hemisphere-aligned; velocities from catmull_rom_angular_velocities.
  QuaternionSpline(Eigen::VectorXd times, std::vector<Eigen::Quaterniond> keys);
  /// With given body angular velocities (rad/s) at the keys.
  QuaternionSpline(Eigen::VectorXd times, std::vector<Eigen::Quaterniond> keys,
                   std::vector<Eigen::Vector3d> angular_velocities);

  Eigen::Index size() const { return times_.size(); }
  const Eigen::VectorXd& times() const { return times_; }
  const std::vector<Eigen::Quaterniond>& keys() const { return keys_; }
  const std::vector<Eigen::Vector3d>& angular_velocities() const { return w_; }

  /// Unit rotation at t.
  Eigen::Quaterniond value(double t) const;
  /// Body-frame angular velocity (rad/s) at t; at an interior knot, the segment to its right.
  Eigen::Vector3d angular_velocity(double t) const;
  /// Batched values; sorted t uses a forward cursor, unsorted binary search.
  void evaluate(std::span<const double> t, std::vector<Eigen::Quaterniond>& out) const;

 private:
  struct Segment {
    Eigen::Vector3d v1, v2, v3;  // rotation vectors of the cumulative form
  };
  void build();
  Eigen::Quaterniond value_at(double t, Eigen::Index& hint) const;

  Eigen::VectorXd times_;
  std::vector<Eigen::Quaterniond> keys_;
  std::vector<Eigen::Vector3d> w_;
  std::vector<Segment> segments_;
};

}  // namespace animkit::curves
