// The cage-weights file (animkit cage --weights-out / --weights-in).
#include "animkit/io/cage_weights.h"

#include <cstdint>
#include <cstring>
#include <ostream>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"

namespace animkit {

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
  if (starts[0] != 0 || starts[points] != nnz)
    throw InputError(path, "byte " + std::to_string(starts_at), "row starts do not span the weights");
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
