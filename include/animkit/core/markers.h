#pragma once
// Optical motion-capture marker trajectories (io reads them from C3D and TRC files; mocap
// solves from them, render draws them).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace animkit {

/// Names, rate, frames × markers positions in metres (in the file's own axes) and a validity
/// mask: a sample that the file marks invalid (negative residual, all-zero coordinates, empty
/// TRC cells) is a gap, valid(f, m) = false and its position is NaN.
struct MarkerTrajectories {
  std::vector<std::string> names;
  double rate = 0;            ///< frames per second
  int first_frame = 1;        ///< the file's number of the first frame (C3D header, TRC Frame#)
  Eigen::MatrixXd positions;  ///< frames × (3 · markers), metres
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> valid;  ///< frames × markers
  std::string source_units;                                   ///< units as declared by the file ("mm", "m", ...)
  char up_axis = 0;  ///< 'y' or 'z' when the file says (C3D POINT:X_SCREEN/Y_SCREEN), else 0

  int frame_count() const { return static_cast<int>(positions.rows()); }
  int marker_count() const { return static_cast<int>(names.size()); }
  /// Index of a marker by exact name, or -1.
  int find(const std::string& name) const;
  Eigen::Vector3d at(int frame, int marker) const { return positions.block<1, 3>(frame, 3 * marker).transpose(); }
  /// Number of invalid samples of one marker.
  int missing(int marker) const;
};

/// Metres per unit for "mm", "cm", "m", "in" (case-insensitive), or 0 if unknown.
double metres_per_unit(const std::string& units);

/// Converts trajectories in metres, `up` 'y' or 'z', into a scene's units and Y-up frame (Z-up
/// data turns −90° about X: (x, y, z) → (x, z, −y)).
MarkerTrajectories to_scene_frame(const MarkerTrajectories& metres, double metres_per_unit, char up);

}  // namespace animkit
