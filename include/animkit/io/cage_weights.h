#pragma once
// Cage weights (deform/cage_deformer.h) saved for reuse: compute once, deform many meshes' poses.
#include <string>

#include "animkit/deform/cage_deformer.h"

namespace animkit {

/// Weights file (`animkit cage --weights-out`), little-endian: "AKCAGEW1", u32 method (0 mvc,
/// 1 green), u32 0, u64 points, u64 cage vertices, u64 cage faces, f64 tolerance, f64 cage size, u64 nnz, then
/// CSR: u64 row_start[points + 1], u32 column[nnz], f64 value[nnz] (dense weights are written
/// with every entry). Written atomically.
void save_cage_weights(const CageWeights& w, const std::string& path);
/// Reads that format; InputError(path, "byte N", ...) for anything malformed. Returns sparse.
CageWeights load_cage_weights(const std::string& path);

}  // namespace animkit
