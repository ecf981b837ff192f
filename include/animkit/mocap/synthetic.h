#pragma once
// Synthetic marker takes from real motion, for testing and benchmarking the solver against a
// known answer: markers attached to bones at known offsets, the clip played, positions sampled,
// optionally with noise, random drop-outs and a long gap.
#include <cstdint>

#include "animkit/clips/clip.h"
#include "animkit/core/markers.h"
#include "animkit/io/marker_set.h"

namespace animkit::mocap {

/// Three markers around every bone at least `min_fraction` of the longest bone: at ¼, ½ and ¾
/// of its length, pushed out perpendicular to it by `radius_fraction` of the longest bone, at
/// 0°, 120° and 240° around it. Named "<joint>_m0..2".
MarkerSet make_bone_marker_set(const Skeleton& skeleton, double min_fraction = 0.25, double radius_fraction = 0.12);

struct SyntheticOptions {
  double noise_sigma = 0;  ///< Gaussian noise per coordinate, skeleton units
  double dropout = 0;      ///< fraction of samples removed at random
  int gap_marker = -1;     ///< a marker missing for `gap_frames` frames from `gap_start`
  int gap_start = 0, gap_frames = 0;
  std::uint64_t seed = 1;
};

/// Samples `clip` at `rate` Hz over its range and returns the markers (skeleton units, Y-up).
/// `joint_positions` (if given) receives frames × (3 · joints) world joint positions: the truth.
MarkerTrajectories synthesize_markers(const Skeleton& skeleton, const Clip& clip, const MarkerSet& set, double rate,
                                      const SyntheticOptions& options = {}, Eigen::MatrixXd* joint_positions = nullptr);

/// World joint positions (frames × 3·joints) of a solved or sampled motion: `clip` sampled at
/// the given frame times.
Eigen::MatrixXd joint_positions_of(const Skeleton& skeleton, const Clip& clip, int frames, double rate);

}  // namespace animkit::mocap
