#include "animkit/core/euler.h"

#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>

#include "animkit/core/error.h"

namespace animkit {

namespace {
constexpr double pi = std::numbers::pi;
double wrap_pi(double a) { return std::remainder(a, 2 * pi); }  // [−π, π]
}  // namespace

EulerAxes parse_euler_order(const std::string& order) {
  if (order.size() != 3) throw InputError("", "Euler order", "\"" + order + "\" must be three axes such as ZXY");
  EulerAxes axes{};
  int seen = 0;
  for (int k = 0; k < 3; ++k) {
    const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(order[k])));
    if (u != 'X' && u != 'Y' && u != 'Z')
      throw InputError("", "Euler order", "\"" + order + "\" must use only X, Y and Z");
    axes[k] = u - 'X';
    seen |= 1 << axes[k];
  }
  if (seen != 7) throw InputError("", "Euler order", "\"" + order + "\" must name each axis once");
  return axes;
}

Eigen::Quaterniond quaternion_from_euler(const Eigen::Vector3d& a, const EulerAxes& axes) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k = 0; k < 3; ++k) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(a[k], Eigen::Vector3d::Unit(axes[k])));
  return q;
}

Eigen::Vector3d euler_from_quaternion(const Eigen::Quaterniond& q, const EulerAxes& axes) {
  Eigen::Vector3d a = q.normalized().toRotationMatrix().eulerAngles(axes[0], axes[1], axes[2]);
  for (int k = 0; k < 3; ++k) a[k] = wrap_pi(a[k]);
  return a;
}

Eigen::Vector3d other_euler_solution(const Eigen::Vector3d& a, const EulerAxes& axes) {
  Eigen::Vector3d b = axes[0] == axes[2] ? Eigen::Vector3d(a[0] + pi, -a[1], a[2] + pi)       // proper Euler
                                         : Eigen::Vector3d(a[0] + pi, pi - a[1], a[2] + pi);  // Tait–Bryan
  for (int k = 0; k < 3; ++k) b[k] = wrap_pi(b[k]);
  return b;
}

Eigen::Vector3d euler_from_quaternion_near(const Eigen::Quaterniond& q, const EulerAxes& axes,
                                           const Eigen::Vector3d& previous) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d e = euler_from_quaternion(q, axes);
  const Eigen::Vector3d candidates[2] = {e, other_euler_solution(e, axes)};
  Eigen::Vector3d best = e;
  double best_d = std::numeric_limits<double>::infinity();
  for (Eigen::Vector3d c : candidates) {
    for (int k = 0; k < 3; ++k) c[k] -= 2 * pi * std::round((c[k] - previous[k]) / (2 * pi));
    // At gimbal lock the formula's other solution may not be one: keep only true solutions.
    if (!quaternion_from_euler(c, axes).toRotationMatrix().isApprox(R, 1e-9)) continue;
    const double d = (c - previous).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

}  // namespace animkit
