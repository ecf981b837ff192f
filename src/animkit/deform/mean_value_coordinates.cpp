#include "animkit/deform/mean_value_coordinates.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "animkit/deform/cage_parallel.h"

namespace animkit {

namespace {

constexpr double kPi = std::numbers::pi;
// π − h below this: the point is on the face (h = π exactly there). The general formula is
// accurate to ~1e-12 down to about this distance (tests/deform/mean_value_coordinates_test.cpp
// sweeps it), so switching here costs no precision.
constexpr double kOnFace = 1e-10;
// |s_i| or sin θ_i below this: the point is coplanar with the face but outside it, where the
// face contributes nothing.
constexpr double kCoplanar = 1e-10;

// Barycentric coordinates of x in triangle (a, b, c) from sub-triangle areas, signed by the
// face normal so a point just off the face still gets coordinates summing to one.
Eigen::Vector3d barycentric(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  return Eigen::Vector3d(n.dot((b - x).cross(c - x)), n.dot((c - x).cross(a - x)), n.dot((a - x).cross(b - x))) / nn;
}

struct Scratch {
  std::vector<Eigen::Vector3d> u;
  std::vector<double> d;
};

// One point: fills w (V.rows() entries).
void mvc_point(const CagePoints& V, const CageFaces& F, const Eigen::Vector3d& x, double eps_d, Scratch& s,
               double* w) {
  const Eigen::Index m = V.rows();
  for (Eigen::Index i = 0; i < m; ++i) w[i] = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Vector3d e = V.row(i).transpose() - x;
    const double d = e.norm();
    if (d < eps_d) {  // at a cage vertex: interpolate it
      w[i] = 1;
      return;
    }
    s.d[i] = d;
    s.u[i] = e / d;
  }
  double total = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int id[3] = {F(f, 0), F(f, 1), F(f, 2)};
    const Eigen::Vector3d* u[3] = {&s.u[id[0]], &s.u[id[1]], &s.u[id[2]]};
    double theta[3], sin_t[3], cos_t[3];
    for (int k = 0; k < 3; ++k) {
      // θ_k = 2 asin(l/2), the angle between u_{k+1} and u_{k-1}: asin keeps precision near 0
      // and π where acos of the dot product loses it. sin θ = l √(1 − l²/4), cos θ = 1 − l²/2.
      const double l = std::min(2.0, (*u[(k + 1) % 3] - *u[(k + 2) % 3]).norm());
      theta[k] = 2 * std::asin(l / 2);
      sin_t[k] = l * std::sqrt(std::max(0.0, 1 - l * l / 4));
      cos_t[k] = 1 - l * l / 2;
    }
    const double h = (theta[0] + theta[1] + theta[2]) / 2;
    if (kPi - h < kOnFace) {  // on the face: its barycentric coordinates, nothing else
      for (Eigen::Index i = 0; i < m; ++i) w[i] = 0;
      const Eigen::Vector3d b = barycentric(x, V.row(id[0]), V.row(id[1]), V.row(id[2]));
      for (int k = 0; k < 3; ++k) w[id[k]] += b[k];
      return;
    }
    if (sin_t[0] < kCoplanar || sin_t[1] < kCoplanar || sin_t[2] < kCoplanar) continue;
    const double sign = u[0]->dot(u[1]->cross(*u[2])) < 0 ? -1.0 : 1.0;
    const double sin_h = std::sin(h), cos_h = std::cos(h);
    double c[3], sv[3];
    bool coplanar = false;
    for (int k = 0; k < 3; ++k) {
      const double sin_h_minus = sin_h * cos_t[k] - cos_h * sin_t[k];  // sin(h − θ_k)
      c[k] = 2 * sin_h * sin_h_minus / (sin_t[(k + 1) % 3] * sin_t[(k + 2) % 3]) - 1;
      sv[k] = sign * std::sqrt(std::max(0.0, 1 - c[k] * c[k]));
      coplanar |= std::abs(sv[k]) <= kCoplanar;
    }
    if (coplanar) continue;
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      const double wk = (theta[k] - c[k1] * theta[k2] - c[k2] * theta[k1]) / (s.d[id[k]] * sin_t[k1] * sv[k2]);
      w[id[k]] += wk;
      total += wk;
    }
  }
  for (Eigen::Index i = 0; i < m; ++i) w[i] /= total;
}

}  // namespace

void mean_value_coordinates(const CagePoints& V, const CageFaces& F, const CagePoints& P, CageWeightMatrix& W,
                            int threads) {
  W.resize(P.rows(), V.rows());
  const double eps_d = 1e-10 * cage_size(V);
  detail::parallel_ranges(static_cast<size_t>(P.rows()), threads, 64, [&](size_t b, size_t e) {
    Scratch s;
    s.u.resize(V.rows());
    s.d.resize(V.rows());
    for (size_t p = b; p < e; ++p) mvc_point(V, F, P.row(p).transpose(), eps_d, s, W.row(p).data());
  });
}

}  // namespace animkit
