#include "animkit/deform/cage_deformer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <vector>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/parallel.h"
#include "animkit/deform/green_coordinates.h"

namespace animkit {

const char* to_string(CageMethod m) { return m == CageMethod::Green ? "green" : "mvc"; }

CageWeights compute_cage_weights(const CagePoints& V, const CageFaces& F, const CagePoints& points, CageMethod method,
                                 int threads, const std::string& file) {
  validate_cage(V, F, file);
  for (Eigen::Index p = 0; p < points.rows(); ++p)
    if (!points.row(p).allFinite()) throw InputError(file, "mesh vertex " + std::to_string(p), "is not finite");
  CageWeights w;
  w.method = method;
  w.cage_vertices = V.rows();
  w.cage_faces = F.rows();
  w.cage_size = cage_size(V);
  if (method == CageMethod::MeanValue) {
    mean_value_coordinates(V, F, points, w.dense, threads);
    return w;
  }
  CageWeightMatrix phi, psi;
  green_coordinates(V, F, points, phi, psi, threads);
  const std::vector<Eigen::Index> outside = green_outside_points(phi);
  if (!outside.empty())
    throw InputError(file, "mesh vertex " + std::to_string(outside[0]),
                     "is outside the cage (" + std::to_string(outside.size()) +
                         " vertices are); Green coordinates are defined inside it only: enlarge the cage or use mvc");
  w.dense.resize(points.rows(), V.rows() + F.rows());
  w.dense.leftCols(V.rows()) = phi;
  w.dense.rightCols(F.rows()) = psi;
  return w;
}

void sparsify_cage_weights(CageWeights& w, double tolerance) {
  if (w.is_sparse) return;
  const Eigen::Index n = w.dense.rows(), m = w.cage_vertices, cols = w.dense.cols();
  std::vector<Eigen::Triplet<double, int>> kept;
  kept.reserve(static_cast<size_t>(n) * 16);
  std::vector<int> order;
  for (Eigen::Index r = 0; r < n; ++r) {
    const double* row = w.dense.row(r).data();
    auto drop_range = [&](Eigen::Index first, Eigen::Index last, double budget, bool renormalise) {
      order.resize(static_cast<size_t>(last - first));
      std::iota(order.begin(), order.end(), static_cast<int>(first));
      std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(row[a]) < std::abs(row[b]); });
      double dropped = 0;
      size_t k = 0;
      for (; k < order.size(); ++k) {
        if (dropped + std::abs(row[order[k]]) > budget) break;
        dropped += std::abs(row[order[k]]);
      }
      double sum_all = 0, sum_kept = 0;
      for (Eigen::Index c = first; c < last; ++c) sum_all += row[c];
      for (size_t i = k; i < order.size(); ++i) sum_kept += row[order[i]];
      const double scale = renormalise && sum_kept != 0 ? sum_all / sum_kept : 1.0;
      for (size_t i = k; i < order.size(); ++i) kept.emplace_back(static_cast<int>(r), order[i], row[order[i]] * scale);
    };
    drop_range(0, m, tolerance, true);
    if (cols > m) drop_range(m, cols, tolerance * w.cage_size, false);
  }
  w.sparse.resize(n, cols);
  w.sparse.setFromTriplets(kept.begin(), kept.end());
  w.sparse.makeCompressed();
  w.dense.resize(0, 0);
  w.is_sparse = true;
  w.tolerance = tolerance;
}

CageWeightsF to_float(const CageWeights& w) {
  CageWeightsF f;
  f.method = w.method;
  f.cage_vertices = w.cage_vertices;
  f.cage_faces = w.cage_faces;
  f.is_sparse = w.is_sparse;
  f.tolerance = w.tolerance;
  f.cage_size = w.cage_size;
  if (w.is_sparse)
    f.sparse = w.sparse.cast<float>();
  else
    f.dense = w.dense.cast<float>();
  return f;
}

void cage_controls(CageMethod method, const CagePoints& rest, const CagePoints& deformed, const CageFaces& faces,
                   CagePoints& controls) {
  if (method == CageMethod::MeanValue) {
    controls = deformed;
    return;
  }
  CagePoints normals;
  green_scaled_normals(rest, deformed, faces, normals);
  controls.resize(deformed.rows() + normals.rows(), 3);
  controls.topRows(deformed.rows()) = deformed;
  controls.bottomRows(normals.rows()) = normals;
}

template <class Scalar>
void deform_with_cage(const CageWeightsT<Scalar>& w,
                      const Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>& controls,
                      Eigen::Matrix<Scalar, Eigen::Dynamic, 3, Eigen::RowMajor>& out, int threads) {
  const Eigen::Index n = w.points();
  out.resize(n, 3);
  // Dense: per row, three dot products against the controls' coordinate rows (a 3 × m copy,
  // contiguous): each weight row is read from memory once and reused from L1, so the product
  // streams W at memory speed (Eigen's general product would pack W first, reading it twice).
  Eigen::Matrix<Scalar, 3, Eigen::Dynamic, Eigen::RowMajor> ct;
  if (!w.is_sparse) ct = controls.transpose();
  // Row blocks of at least 2048 points: below that a thread costs more than it saves.
  parallel_ranges(static_cast<size_t>(n), threads, 2048, [&](size_t b, size_t e) {
    const Eigen::Index rows = static_cast<Eigen::Index>(e - b);
    if (w.is_sparse) {
      out.middleRows(b, rows).noalias() = w.sparse.middleRows(b, rows) * controls;
      return;
    }
    for (size_t r = b; r < e; ++r) {
      const auto row = w.dense.row(r);
      out(r, 0) = row.dot(ct.row(0));
      out(r, 1) = row.dot(ct.row(1));
      out(r, 2) = row.dot(ct.row(2));
    }
  });
}

template void deform_with_cage<double>(const CageWeights&,
                                       const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>&,
                                       Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>&, int);
template void deform_with_cage<float>(const CageWeightsF&,
                                      const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>&,
                                      Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>&, int);

}  // namespace animkit
