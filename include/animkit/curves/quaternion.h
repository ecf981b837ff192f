#pragma once
// Interpolation between two unit quaternions: shortest-path slerp (exact and fast), nlerp.
// Templated on the scalar: runtime tracks are float, solvers double.
#include <Eigen/Geometry>
#include <cmath>

namespace animkit::curves {

/// Spherical linear interpolation along the shorter arc (glTF's LINEAR rotation sampler):
/// q(t) = sin((1-t)a)/sin(a) q0 + s sin(t a)/sin(a) q1, a = acos|q0·q1|, s = sign(q0·q1).
/// Falls back to normalised lerp when the angle is tiny, as the specification allows.
template <class S>
Eigen::Quaternion<S> slerp(const Eigen::Quaternion<S>& q0, const Eigen::Quaternion<S>& q1, S t) {
  S d = q0.coeffs().dot(q1.coeffs());
  const S sign = d < 0 ? S(-1) : S(1);
  d = std::abs(d);
  S w0, w1;
  if (d > S(1) - S(64) * std::numeric_limits<S>::epsilon()) {
    w0 = S(1) - t;
    w1 = t;
  } else {
    const S a = std::acos(std::min(d, S(1)));
    const S inv = S(1) / std::sin(a);
    w0 = std::sin((S(1) - t) * a) * inv;
    w1 = std::sin(t * a) * inv;
  }
  Eigen::Quaternion<S> q;
  q.coeffs() = w0 * q0.coeffs() + (sign * w1) * q1.coeffs();
  q.normalize();  // inputs in files are not always unit length (0.707 literals)
  return q;
}

/// Normalised linear interpolation along the shorter arc: cheap, not constant speed.
template <class S>
Eigen::Quaternion<S> nlerp(const Eigen::Quaternion<S>& q0, const Eigen::Quaternion<S>& q1, S t) {
  const S sign = q0.coeffs().dot(q1.coeffs()) < 0 ? S(-1) : S(1);
  Eigen::Quaternion<S> q;
  q.coeffs() = (S(1) - t) * q0.coeffs() + (sign * t) * q1.coeffs();
  q.normalize();
  return q;
}

/// sin(t·a)/sin(a) as a function of x = cos(a), by its power series in (x − 1):
/// b0 = t, b_i = b_{i−1} (t² − i²) / (i (2i + 1)). Branch-free and accurate to float
/// rounding for x ≥ 0.7 (a ≤ 45.6°) with 9 terms; used by slerp_fast.
template <class S>
inline S slerp_weight_series(S t, S x) {
  constexpr int kTerms = 9;
  const S y = x - S(1);
  // Horner evaluation of Σ b_i y^i with b_i = b_{i-1} c_i, c_i = (t² − i²)/(i(2i+1)).
  S acc = S(1);
  const S t2 = t * t;
  for (int i = kTerms; i >= 1; --i) {
    const S c = (t2 - S(i * i)) / S(i * (2 * i + 1));
    acc = S(1) + c * y * acc;
  }
  return t * acc;
}

/// Slerp with the same result as slerp() to float precision, but without acos/sin for the
/// angles that keyframed clips have between neighbouring keys (up to ~45°); wider arcs take
/// the exact path.
template <class S>
Eigen::Quaternion<S> slerp_fast(const Eigen::Quaternion<S>& q0, const Eigen::Quaternion<S>& q1, S t) {
  S d = q0.coeffs().dot(q1.coeffs());
  const S sign = d < 0 ? S(-1) : S(1);
  d = std::abs(d);
  if (d < S(0.7)) return slerp(q0, q1, t);
  const S w0 = slerp_weight_series(S(1) - t, d);
  const S w1 = slerp_weight_series(t, d);
  Eigen::Quaternion<S> q;
  q.coeffs() = w0 * q0.coeffs() + (sign * w1) * q1.coeffs();
  q.normalize();
  return q;
}

}  // namespace animkit::curves
