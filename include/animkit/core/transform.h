#pragma once
// Translation / rotation / scale of a joint or node, and its matrix.
// Runtime animation data is float, as in glTF; solvers work in double and convert.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace animkit {

using Vec3 = Eigen::Vector3f;
using Quat = Eigen::Quaternionf;
using Mat4 = Eigen::Matrix4f;  // column-major, as glTF stores matrices

struct Transform {
  Vec3 translation = Vec3::Zero();
  Quat rotation = Quat::Identity();
  Vec3 scale = Vec3::Ones();

  static Transform identity() { return {}; }
  /// M = T · R · S (glTF's order).
  Mat4 matrix() const;
  /// Inverse of matrix(): decomposes an affine matrix without shear or reflection into TRS.
  static Transform from_matrix(const Mat4& m);
};

/// Writes T·R·S into a 4×4 column-major matrix without going through Eigen's Transform
/// (the hot FK path calls this once per joint per frame).
inline Mat4 trs_matrix(const Vec3& t, const Quat& q, const Vec3& s) {
  const float x = q.x(), y = q.y(), z = q.z(), w = q.w();
  const float xx = x * x, yy = y * y, zz = z * z;
  const float xy = x * y, xz = x * z, yz = y * z, wx = w * x, wy = w * y, wz = w * z;
  Mat4 m;
  m(0, 0) = (1 - 2 * (yy + zz)) * s.x();
  m(0, 1) = 2 * (xy - wz) * s.y();
  m(0, 2) = 2 * (xz + wy) * s.z();
  m(0, 3) = t.x();
  m(1, 0) = 2 * (xy + wz) * s.x();
  m(1, 1) = (1 - 2 * (xx + zz)) * s.y();
  m(1, 2) = 2 * (yz - wx) * s.z();
  m(1, 3) = t.y();
  m(2, 0) = 2 * (xz - wy) * s.x();
  m(2, 1) = 2 * (yz + wx) * s.y();
  m(2, 2) = (1 - 2 * (xx + yy)) * s.z();
  m(2, 3) = t.z();
  m(3, 0) = 0;
  m(3, 1) = 0;
  m(3, 2) = 0;
  m(3, 3) = 1;
  return m;
}

inline Mat4 Transform::matrix() const { return trs_matrix(translation, rotation, scale); }

}  // namespace animkit
