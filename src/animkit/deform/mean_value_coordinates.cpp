#include "animkit/deform/mean_value_coordinates.h"

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "animkit/core/parallel.h"

namespace animkit {

namespace {

// A point closer than this (× cage size) to a face's plane, with its projection inside the
// face, is on the face: it gets the face's barycentric coordinates (the limit of the weights).
constexpr double kOnPlane = 1e-12;
// |s_k| (the sine of a spherical angle) below this, with x's projection outside the face: x
// is coplanar with the face but away from it, where the face's contribution vanishes (Ju et
// al.: skip it); the skipped part is O(s), computing it would cost O(1e-16 / s). Small s
// alone is not enough: near a face's interior or an edge the spherical angles tend to π too,
// and there the face carries the largest weights.
constexpr double kCoplanar = 1e-8;

// Barycentric coordinates of x's projection onto the plane of triangle (a, b, c).
Eigen::Vector3d barycentric(const Eigen::Vector3d& x, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double nn = n.squaredNorm();
  return Eigen::Vector3d(n.dot((b - x).cross(c - x)), n.dot((c - x).cross(a - x)), n.dot((a - x).cross(b - x))) / nn;
}

struct Scratch {
  std::vector<double> d;  // |p_i − x| per cage vertex
};

struct FaceData {
  Eigen::Vector3d n;  // (p1 − p0) × (p2 − p0)
  double n_norm;
};

// One point: fills w (V.rows() entries).
void mvc_point(const CagePoints& V, const CageFaces& F, const std::vector<FaceData>& faces, const Eigen::Vector3d& x,
               double eps_d, double eps_plane, Scratch& s, double* w) {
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
  }
  double total = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int id[3] = {F(f, 0), F(f, 1), F(f, 2)};
    // h = n·(p0 − x), 6 × the signed volume of (x, p0, p1, p2), from the face normal: accurate
    // however close x is to the plane, where Ju et al.'s det[u0, u1, u2] of unit vectors
    // would be rounding noise.
    const double height = faces[f].n.dot(V.row(id[0]).transpose() - x);
    if (std::abs(height) < eps_plane * faces[f].n_norm) {
      const Eigen::Vector3d b = barycentric(x, V.row(id[0]), V.row(id[1]), V.row(id[2]));
      if (b.minCoeff() >= -1e-12) {  // on the face (or its edges): its barycentric coordinates
        for (Eigen::Index i = 0; i < m; ++i) w[i] = 0;
        for (int k = 0; k < 3; ++k) w[id[k]] += b[k];
        return;
      }
      continue;  // in its plane but outside it: no contribution
    }
    // Everything from e_k = p_k − x and the cage's own edges, never from differences of unit
    // vectors: for far points (thin spherical triangles) those lose ~log10(r²) digits.
    // cr_k = e_{k+1} × e_{k+2} = e_{k+1} × (p_{k+2} − p_{k+1}) (twice the area of x, p_{k+1},
    // p_{k+2}) and dt_k = e_{k+1}·e_{k+2} give the arc θ_k = atan2(|cr_k|, dt_k) opposite u_k.
    Eigen::Vector3d e[3], cr[3];
    for (int k = 0; k < 3; ++k) e[k] = V.row(id[k]).transpose() - x;
    double theta[3], cr_norm[3];
    bool on_edge_line = false;
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      cr[k] = e[k1].cross(V.row(id[k2]).transpose() - V.row(id[k1]).transpose());
      cr_norm[k] = cr[k].norm();
      theta[k] = std::atan2(cr_norm[k], e[k1].dot(e[k2]));
      on_edge_line |= cr_norm[k] <= 1e-300;
    }
    if (on_edge_line) continue;  // x on the line through an edge, outside it: coplanar
    // The spherical angle at u_k, between the planes (x, p_k, p_{k+1}) and (x, p_k, p_{k+2}):
    // c_k its cosine from their normals cr_{k+2} and −cr_{k+1}, s_k its sine (signed with the
    // orientation, as Ju et al.'s sign(det) √(1 − c²), but without the cancellation).
    double c[3];
    bool coplanar = false;
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      const double den = cr_norm[k1] * cr_norm[k2];
      c[k] = -cr[k2].dot(cr[k1]) / den;
      coplanar |= std::abs(height * s.d[id[k]] / den) <= kCoplanar;
    }
    if (coplanar && barycentric(x, V.row(id[0]), V.row(id[1]), V.row(id[2])).minCoeff() < -1e-6) continue;
    // Ju et al.'s w_k = (θ_k − c_{k+1} θ_{k+2} − c_{k+2} θ_{k+1}) / (d_k sin θ_{k+1} s_{k+2})
    // simplifies, with sin θ_j = |cr_j| / (d_{j+1} d_{j+2}) and s_j = h d_j / (|cr_{j+1}| |cr_{j+2}|)
    // (h = 6 × the volume of x, p0, p1, p2), to (θ_k − …) |cr_k| / h.
    for (int k = 0; k < 3; ++k) {
      const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
      const double wk = (theta[k] - c[k1] * theta[k2] - c[k2] * theta[k1]) * cr_norm[k] / height;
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
  const double size = cage_size(V);
  std::vector<FaceData> faces(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    faces[f].n = (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0))).transpose();
    faces[f].n_norm = faces[f].n.norm();
  }
  parallel_ranges(static_cast<size_t>(P.rows()), threads, 64, [&](size_t b, size_t e) {
    Scratch s;
    s.d.resize(V.rows());
    for (size_t p = b; p < e; ++p)
      mvc_point(V, F, faces, P.row(p).transpose(), kOnPlane * size, kOnPlane * size, s, W.row(p).data());
  });
}

}  // namespace animkit
