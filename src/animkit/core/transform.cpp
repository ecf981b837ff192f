#include "animkit/core/transform.h"

namespace animkit {

Transform Transform::from_matrix(const Mat4& m) {
  Transform x;
  x.translation = m.block<3, 1>(0, 3);
  Eigen::Matrix3f a = m.block<3, 3>(0, 0);
  x.scale = Vec3(a.col(0).norm(), a.col(1).norm(), a.col(2).norm());
  if (a.determinant() < 0) x.scale.x() = -x.scale.x();  // keep R a proper rotation
  for (int c = 0; c < 3; ++c)
    if (x.scale[c] != 0) a.col(c) /= x.scale[c];
  x.rotation = Quat(a).normalized();
  return x;
}

}  // namespace animkit
