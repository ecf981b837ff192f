#pragma once
// Rotations shared by the procedural solvers (private).
#include <cmath>

#include <Eigen/Geometry>

namespace animkit::procedural::detail {

/// The smallest rotation taking unit vector a to unit vector b (three.js's setFromUnitVectors:
/// opposite vectors, a·b + 1 < 1e-8, give a half turn about an axis perpendicular to a).
inline Eigen::Quaterniond from_to(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  double r = a.dot(b) + 1;
  Eigen::Quaterniond q;
  if (r < 1e-8) {
    r = 0;
    q = std::abs(a.x()) > std::abs(a.z()) ? Eigen::Quaterniond(r, -a.y(), a.x(), 0)
                                          : Eigen::Quaterniond(r, 0, -a.z(), a.y());
  } else {
    const Eigen::Vector3d c = a.cross(b);
    q = Eigen::Quaterniond(r, c.x(), c.y(), c.z());
  }
  return q.normalized();
}

}  // namespace animkit::procedural::detail
