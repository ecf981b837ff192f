#pragma once
// The markers' frame against the skeleton's: how many metres a skeleton unit is and which way
// is up in the marker file, from the data when nobody says. A skeleton in CMU's units solved
// as if in metres fits its markers to metres of RMS; a Z-up take read as Y-up lies on its back.
// Neither may pass silently: an estimate is used and said, a given value that the markers
// contradict is warned about, and a fit no skeleton could make is an error.
#include <string>

#include "animkit/core/markers.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::mocap {

/// The up axis of marker trajectories (metres, the file's axes): the file's (C3D
/// POINT:X_SCREEN/Y_SCREEN) if it says, else 'y' or 'z', whichever the marker cloud of a frame
/// is taller along (the median over the frames). A person stands taller than wide.
char estimate_up_axis(const MarkerTrajectories& metres);

/// The skeleton's height in its own units: its rest pose's extent along Y.
double skeleton_height(const Skeleton& skeleton);

/// Metres per skeleton unit from the marker cloud's height (the median over frames where at
/// least 80% of the markers are seen, along `up`) against the skeleton's, snapped to m, cm, mm
/// or in when within 10% of one. 0 when the markers or the skeleton have no height.
double estimate_metres_per_unit(const Skeleton& skeleton, const MarkerTrajectories& metres, char up);

/// How the markers meet the skeleton, and whence each value came.
struct MarkerFrame {
  double metres_per_unit = 1;
  char up = 'y';
  std::string units_from;  ///< "given", "the skeleton's file" or "estimated"
  std::string up_from;     ///< "given", "the marker file" or "estimated"
};

/// The frame a solve or a render uses: `given_mpu` (> 0) or the skeleton file's declared unit
/// (`declared_mpu` > 0: an ASF's :units, glTF's and OpenSim's metres) or the estimate, and
/// `given_up` ('y'/'z') or the file's or the estimate. Warns (naming `file`) when it estimates,
/// and when a given or declared unit is more than 20% from what the markers' height says.
MarkerFrame resolve_marker_frame(const Skeleton& skeleton, const MarkerTrajectories& metres, double given_mpu,
                                 double declared_mpu, char given_up, const std::string& file);

/// InputError unless the fit is one a skeleton can make: a mean marker RMS above 5% of the
/// skeleton's height is a wrong unit or axis, not motion (the message says which were used).
void require_plausible_fit(const Skeleton& skeleton, const MarkerFrame& frame, double mean_rms_m,
                           const std::string& file);

}  // namespace animkit::mocap
