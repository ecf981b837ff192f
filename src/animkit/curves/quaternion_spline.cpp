#include "animkit/curves/quaternion_spline.h"

#include <stdexcept>
#include <utility>

namespace animkit::curves {

namespace {

std::span<const double> as_span(const Eigen::VectorXd& v) { return {v.data(), static_cast<std::size_t>(v.size())}; }

void check_keys(const Eigen::VectorXd& times, std::vector<Eigen::Quaterniond>& keys) {
  validate_knots(as_span(times), 1, "a quaternion spline");
  if (keys.size() != static_cast<std::size_t>(times.size()))
    detail::fail("keys", std::to_string(keys.size()) + " rotations for " + std::to_string(times.size()) +
                             " knots (need one per knot)");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const double n = keys[i].norm();
    if (!std::isfinite(n)) detail::fail("key " + std::to_string(i), "quaternion is not finite");
    if (n < 1e-12) detail::fail("key " + std::to_string(i), "quaternion has zero length");
    keys[i].coeffs() /= n;
  }
  align_hemispheres(keys);
}

}  // namespace

std::vector<Eigen::Vector3d> catmull_rom_angular_velocities(const Eigen::VectorXd& times,
                                                            const std::vector<Eigen::Quaterniond>& keys) {
  std::vector<Eigen::Quaterniond> q = keys;
  check_keys(times, q);
  const std::size_t n = q.size();
  std::vector<Eigen::Vector3d> w(n, Eigen::Vector3d::Zero());
  if (n < 2) return w;
  // Geodesic velocities; body frame, and the same at both ends of the geodesic.
  std::vector<Eigen::Vector3d> v(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i)
    v[i] = quat_log(Eigen::Quaterniond(q[i].conjugate() * q[i + 1])) / (times[i + 1] - times[i]);
  w[0] = v[0];
  w[n - 1] = v[n - 2];
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = times[i] - times[i - 1], h1 = times[i + 1] - times[i];
    w[i] = (h1 * v[i - 1] + h0 * v[i]) / (h0 + h1);
  }
  return w;
}

QuaternionSpline::QuaternionSpline(Eigen::VectorXd times, std::vector<Eigen::Quaterniond> keys)
    : times_(std::move(times)), keys_(std::move(keys)) {
  check_keys(times_, keys_);
  w_ = catmull_rom_angular_velocities(times_, keys_);
  build();
}

QuaternionSpline::QuaternionSpline(Eigen::VectorXd times, std::vector<Eigen::Quaterniond> keys,
                                   std::vector<Eigen::Vector3d> angular_velocities)
    : times_(std::move(times)), keys_(std::move(keys)), w_(std::move(angular_velocities)) {
  check_keys(times_, keys_);
  if (w_.size() != keys_.size())
    detail::fail("angular_velocities", std::to_string(w_.size()) + " velocities for " + std::to_string(keys_.size()) +
                                           " keys (need one per key)");
  for (std::size_t i = 0; i < w_.size(); ++i)
    if (!w_[i].allFinite()) detail::fail("angular_velocities", "velocity " + std::to_string(i) + " is not finite");
  build();
}

void QuaternionSpline::build() {
  const std::size_t n = keys_.size();
  segments_.resize(n > 0 ? n - 1 : 0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = times_[i + 1] - times_[i];
    Segment& s = segments_[i];
    s.v1 = h * w_[i] / 3.0;
    s.v3 = h * w_[i + 1] / 3.0;
    const Eigen::Quaterniond p1 = keys_[i] * quat_exp(s.v1);
    const Eigen::Quaterniond p2 = keys_[i + 1] * quat_exp(Eigen::Vector3d(-s.v3));
    s.v2 = quat_log(Eigen::Quaterniond(p1.conjugate() * p2));
  }
}

// inline: only used in this file; lets GCC inline it into the batch loop even under -fPIC.
inline Eigen::Quaterniond QuaternionSpline::value_at(double t, Eigen::Index& hint) const {
  detail::check_time(t);
  const Eigen::Index n = times_.size();
  if (n == 1 || t <= times_[0]) return keys_.front();
  if (t >= times_[n - 1]) return keys_.back();
  hint = find_segment(as_span(times_), t, hint);
  const Eigen::Index i = hint;
  const double u = (t - times_[i]) / (times_[i + 1] - times_[i]);
  const double v = 1.0 - u;
  const Segment& s = segments_[static_cast<std::size_t>(i)];
  Eigen::Quaterniond q = keys_[static_cast<std::size_t>(i)] * quat_exp(Eigen::Vector3d((1.0 - v * v * v) * s.v1)) *
                         quat_exp(Eigen::Vector3d((3.0 - 2.0 * u) * u * u * s.v2)) *
                         quat_exp(Eigen::Vector3d(u * u * u * s.v3));
  q.normalize();
  return q;
}

Eigen::Quaterniond QuaternionSpline::value(double t) const {
  if (times_.size() == 0) throw std::logic_error("QuaternionSpline::value on an empty track");
  Eigen::Index hint = -1;
  return value_at(t, hint);
}

Eigen::Vector3d QuaternionSpline::angular_velocity(double t) const {
  if (times_.size() == 0) throw std::logic_error("QuaternionSpline::angular_velocity on an empty track");
  detail::check_time(t);
  const Eigen::Index n = times_.size();
  if (n == 1 || t < times_[0] || t > times_[n - 1]) return Eigen::Vector3d::Zero();
  const Eigen::Index i = find_segment(as_span(times_), t);
  const double h = times_[i + 1] - times_[i];
  const double u = (t - times_[i]) / h;
  const double v = 1.0 - u;
  const Segment& s = segments_[static_cast<std::size_t>(i)];
  // q = p0 A B C with A = exp(b1 v1), ...: body velocity = C^-1 B^-1 (b1' v1) + C^-1 (b2' v2) + b3' v3.
  const Eigen::Quaterniond B = quat_exp(Eigen::Vector3d((3.0 - 2.0 * u) * u * u * s.v2));
  const Eigen::Quaterniond C = quat_exp(Eigen::Vector3d(u * u * u * s.v3));
  const Eigen::Vector3d wa = (3.0 * v * v) * s.v1, wb = (6.0 * u * v) * s.v2, wc = (3.0 * u * u) * s.v3;
  const Eigen::Quaterniond Ci = C.conjugate(), BCi = (B * C).conjugate();
  return (BCi * wa + Ci * wb + wc) / h;
}

void QuaternionSpline::evaluate(std::span<const double> t, std::vector<Eigen::Quaterniond>& out) const {
  if (times_.size() == 0) throw std::logic_error("QuaternionSpline::evaluate on an empty track");
  out.resize(t.size());
  Eigen::Index hint = 0;
  for (std::size_t k = 0; k < t.size(); ++k) out[k] = value_at(t[k], hint);
}

}  // namespace animkit::curves
