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
      for (size_t i = k; i < order.size(); ++i)
        kept.emplace_back(static_cast<int>(r), order[i], row[order[i]] * scale);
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

template void deform_with_cage<double>(const CageWeights&, const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>&,
                                       Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>&, int);
template void deform_with_cage<float>(const CageWeightsF&, const Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>&,
                                      Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>&, int);

// ---------------------------------------------------------------------------------------------
// Weights file.

static constexpr char kMagic[8] = {'A', 'K', 'C', 'A', 'G', 'E', 'W', '1'};

template <class T>
static void put(std::ostream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);  // x86-64 and aarch64: little-endian
}

void save_cage_weights(const CageWeights& w, const std::string& path) {
  write_file_atomic(path, [&](std::ostream& out) {
    out.write(kMagic, 8);
    put<uint32_t>(out, w.method == CageMethod::Green ? 1 : 0);
    put<uint32_t>(out, 0);
    put<uint64_t>(out, w.points());
    put<uint64_t>(out, w.cage_vertices);
    put<uint64_t>(out, w.cage_faces);
    put<double>(out, w.tolerance);
    put<double>(out, w.cage_size);
    put<uint64_t>(out, w.stored());
    const Eigen::Index n = w.points(), cols = w.controls();
    if (w.is_sparse) {
      for (Eigen::Index r = 0; r <= n; ++r) put<uint64_t>(out, w.sparse.outerIndexPtr()[r]);
      for (Eigen::Index k = 0; k < w.sparse.nonZeros(); ++k) put<uint32_t>(out, w.sparse.innerIndexPtr()[k]);
      out.write(reinterpret_cast<const char*>(w.sparse.valuePtr()), w.sparse.nonZeros() * sizeof(double));
    } else {
      for (Eigen::Index r = 0; r <= n; ++r) put<uint64_t>(out, uint64_t(r) * cols);
      for (Eigen::Index r = 0; r < n; ++r)
        for (Eigen::Index c = 0; c < cols; ++c) put<uint32_t>(out, static_cast<uint32_t>(c));
      out.write(reinterpret_cast<const char*>(w.dense.data()), w.dense.size() * sizeof(double));
    }
  });
}

CageWeights load_cage_weights(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  size_t at = 0;
  auto need = [&](size_t n, const char* what) {
    if (bytes.size() - at < n)
      throw InputError(path, "byte " + std::to_string(at), std::string("file ends inside the ") + what);
  };
  auto get = [&](auto& v, const char* what) {
    need(sizeof v, what);
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
  };
  need(8, "magic");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) throw InputError(path, "byte 0", "not an animkit cage weights file");
  at = 8;
  uint32_t method, reserved;
  uint64_t points, verts, faces, nnz;
  double tol, size;
  get(method, "header");
  get(reserved, "header");
  get(points, "header");
  get(verts, "header");
  get(faces, "header");
  get(tol, "header");
  get(size, "header");
  get(nnz, "header");
  if (method > 1) throw InputError(path, "byte 8", "unknown method " + std::to_string(method));
  const uint64_t cols = verts + (method == 1 ? faces : 0);
  if (verts > (1u << 30) || faces > (1u << 30) || points > (uint64_t(1) << 31))
    throw InputError(path, "byte 16", "implausible sizes");
  // Every count is checked against the bytes that are actually there before anything is allocated.
  if (nnz > (bytes.size() - at) / 12 || points + 1 > (bytes.size() - at) / 8)
    throw InputError(path, "byte " + std::to_string(at), "the file is shorter than its header says");
  need((points + 1) * 8 + nnz * 12, "weights");
  CageWeights w;
  w.method = method == 1 ? CageMethod::Green : CageMethod::MeanValue;
  w.cage_vertices = static_cast<Eigen::Index>(verts);
  w.cage_faces = static_cast<Eigen::Index>(faces);
  w.tolerance = tol;
  w.cage_size = size;
  w.is_sparse = true;
  std::vector<uint64_t> starts(points + 1);
  std::memcpy(starts.data(), bytes.data() + at, starts.size() * 8);
  const size_t starts_at = at;
  at += starts.size() * 8;
  if (starts[0] != 0 || starts[points] != nnz) throw InputError(path, "byte " + std::to_string(starts_at), "row starts do not span the weights");
  for (uint64_t r = 0; r < points; ++r)
    if (starts[r + 1] < starts[r])
      throw InputError(path, "byte " + std::to_string(starts_at + 8 * (r + 1)), "row starts decrease");
  std::vector<Eigen::Triplet<double, int>> t;
  t.reserve(nnz);
  const size_t cols_at = at, vals_at = at + nnz * 4;
  for (uint64_t r = 0; r < points; ++r)
    for (uint64_t k = starts[r]; k < starts[r + 1]; ++k) {
      uint32_t c;
      double v;
      std::memcpy(&c, bytes.data() + cols_at + 4 * k, 4);
      std::memcpy(&v, bytes.data() + vals_at + 8 * k, 8);
      if (c >= cols) throw InputError(path, "byte " + std::to_string(cols_at + 4 * k), "column outside the controls");
      if (!std::isfinite(v)) throw InputError(path, "byte " + std::to_string(vals_at + 8 * k), "weight is not finite");
      t.emplace_back(static_cast<int>(r), static_cast<int>(c), v);
    }
  w.sparse.resize(static_cast<Eigen::Index>(points), static_cast<Eigen::Index>(cols));
  w.sparse.setFromTriplets(t.begin(), t.end());
  w.sparse.makeCompressed();
  return w;
}

}  // namespace animkit
