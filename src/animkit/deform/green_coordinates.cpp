#include "animkit/deform/green_coordinates.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "animkit/core/parallel.h"

namespace animkit {

namespace {

constexpr double kPi = std::numbers::pi;

double sgn(double x) { return x > 0 ? 1.0 : x < 0 ? -1.0 : 0.0; }

double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a×b| and a·b: accurate at every angle, unlike acos of the normalised dot.
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// ∫ over the planar triangle (p, v1, v2) of 1/‖ξ − η‖, up to the paper's −1/(4π) factor and
// sign handling (Lipman et al. 2008, GCTriInt), here with η at the origin.
double tri_int(const Eigen::Vector3d& p, const Eigen::Vector3d& v1, const Eigen::Vector3d& v2, double tiny) {
  const Eigen::Vector3d pv1 = p - v1, v21 = v2 - v1;
  if (pv1.norm() < tiny || (v2 - p).norm() < tiny) return 0;  // the triangle (p, v1, v2) is a segment
  const double alpha = angle(v21, pv1);
  const double beta = angle(v1 - p, v2 - p);
  const double lambda = pv1.squaredNorm() * std::sin(alpha) * std::sin(alpha);
  if (lambda < tiny * tiny) return 0;  // p on the line v1 v2: zero area
  const double c = p.squaredNorm();
  const double sc = std::sqrt(c), sl = std::sqrt(lambda);
  double I[2];
  const double thetas[2] = {kPi - alpha, kPi - alpha - beta};
  for (int k = 0; k < 2; ++k) {
    const double S = std::sin(thetas[k]), C = std::cos(thetas[k]);
    if (std::abs(S) < 1e-15) {
      I[k] = 0;
      continue;
    }
    const double first = sc > 0 ? 2 * sc * std::atan(sc * C / std::sqrt(lambda + S * S * c)) : 0.0;
    const double arg = (2 * sl * S * S / ((1 - C) * (1 - C))) *
                       (1 - 2 * c * C / (c * (1 + C) + lambda + std::sqrt(lambda * lambda + lambda * c * S * S)));
    I[k] = -sgn(S) / 2 * (first + sl * std::log(arg));
  }
  return -1 / (4 * kPi) * std::abs(I[0] - I[1] - sc * beta);
}

void green_point(const CagePoints& V, const CageFaces& F, const std::vector<Eigen::Vector3d>& normals,
                 const Eigen::Vector3d& eta, double tiny, double* phi, double* psi) {
  for (Eigen::Index i = 0; i < V.rows(); ++i) phi[i] = 0;
  for (Eigen::Index j = 0; j < F.rows(); ++j) {
    const Eigen::Vector3d& n = normals[j];
    Eigen::Vector3d v[3];
    for (int l = 0; l < 3; ++l) v[l] = V.row(F(j, l)).transpose() - eta;
    const Eigen::Vector3d p = v[0].dot(n) * n;
    double I[3], II[3], s[3];
    Eigen::Vector3d N[3];
    for (int l = 0; l < 3; ++l) {
      const Eigen::Vector3d& a = v[l];
      const Eigen::Vector3d& b = v[(l + 1) % 3];
      s[l] = sgn((a - p).cross(b - p).dot(n));
      I[l] = tri_int(p, a, b, tiny);
      II[l] = tri_int(Eigen::Vector3d::Zero(), b, a, tiny);
      const Eigen::Vector3d q = b.cross(a);
      const double qn = q.norm();
      N[l] = qn > 0 ? Eigen::Vector3d(q / qn) : Eigen::Vector3d::Zero();
    }
    const double Isum = -std::abs(s[0] * I[0] + s[1] * I[1] + s[2] * I[2]);
    psi[j] = -Isum;
    const Eigen::Vector3d w = n * Isum + N[0] * II[0] + N[1] * II[1] + N[2] * II[2];
    if (w.norm() > 1e-14) {
      for (int l = 0; l < 3; ++l) {
        const Eigen::Vector3d& Nn = N[(l + 1) % 3];
        const double den = Nn.dot(v[l]);
        if (den != 0) phi[F(j, l)] += Nn.dot(w) / den;
      }
    }
  }
}

}  // namespace

void green_coordinates(const CagePoints& V, const CageFaces& F, const CagePoints& P, CageWeightMatrix& phi,
                       CageWeightMatrix& psi, int threads) {
  phi.resize(P.rows(), V.rows());
  psi.resize(P.rows(), F.rows());
  std::vector<Eigen::Vector3d> normals(F.rows());
  for (Eigen::Index j = 0; j < F.rows(); ++j)
    normals[j] = (V.row(F(j, 1)) - V.row(F(j, 0))).cross(V.row(F(j, 2)) - V.row(F(j, 0))).normalized().transpose();
  const double tiny = 1e-12 * cage_size(V);
  parallel_ranges(static_cast<size_t>(P.rows()), threads, 16, [&](size_t b, size_t e) {
    for (size_t p = b; p < e; ++p)
      green_point(V, F, normals, P.row(p).transpose(), tiny, phi.row(p).data(), psi.row(p).data());
  });
}

std::vector<Eigen::Index> green_outside_points(const CageWeightMatrix& phi) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index p = 0; p < phi.rows(); ++p)
    if (!(std::abs(phi.row(p).sum() - 1) < 1e-6)) out.push_back(p);
  return out;
}

void green_scaled_normals(const CagePoints& rest, const CagePoints& deformed, const CageFaces& F, CagePoints& out) {
  out.resize(F.rows(), 3);
  for (Eigen::Index j = 0; j < F.rows(); ++j) {
    const Eigen::Vector3d a = rest.row(F(j, 0)), ad = deformed.row(F(j, 0));
    const Eigen::Vector3d u = rest.row(F(j, 1)).transpose() - a, v = rest.row(F(j, 2)).transpose() - a;
    const Eigen::Vector3d ud = deformed.row(F(j, 1)).transpose() - ad, vd = deformed.row(F(j, 2)).transpose() - ad;
    const Eigen::Vector3d nd = ud.cross(vd);
    const double area = u.cross(v).norm() / 2;
    const double s = std::sqrt(std::max(0.0, ud.squaredNorm() * v.squaredNorm() - 2 * ud.dot(vd) * u.dot(v) +
                                                 vd.squaredNorm() * u.squaredNorm())) /
                     (std::sqrt(8.0) * area);
    const double len = nd.norm();
    out.row(j) = len > 0 ? Eigen::RowVector3d(s * nd.transpose() / len) : Eigen::RowVector3d::Zero();
  }
}

}  // namespace animkit
