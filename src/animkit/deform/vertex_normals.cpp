#include "animkit/deform/vertex_normals.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace animkit {

void vertex_normals(const float* p, size_t n, std::span<const uint32_t> idx, float* out) {
  using V3 = Eigen::Vector3f;
  std::fill(out, out + 3 * n, 0.0f);
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const uint32_t a = idx[t], b = idx[t + 1], c = idx[t + 2];
    if (a >= n || b >= n || c >= n) continue;
    const Eigen::Map<const V3> pa(p + 3 * a), pb(p + 3 * b), pc(p + 3 * c);
    const V3 f = (pb - pa).cross(pc - pa);  // length = 2 × area: area weighting for free
    for (uint32_t v : {a, b, c}) Eigen::Map<V3>(out + 3 * v) += f;
  }
  for (size_t v = 0; v < n; ++v) {
    Eigen::Map<V3> m(out + 3 * v);
    const float len = m.norm();
    if (len > 0 && std::isfinite(len))
      m /= len;
    else
      m = V3::UnitY();
  }
}

}  // namespace animkit
