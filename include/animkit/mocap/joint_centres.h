#pragma once
// Functional joint centres: where the skeleton's joints are inside the marker cloud, from the
// markers' relative motion alone (no template, no offsets). A segment with three or more
// points is a rigid cluster whose pose per frame is a least-squares rigid fit (Umeyama); the
// markers of the next marked segment, seen in that cluster's frame, turn about a point fixed
// in it — the joint centre, a sphere fit with one radius per marker (the pivot methods of
// the functional-joint-centre literature: Halvorsen 2003, Gamage & Lasenby 2002; in graphics
// O'Brien et al. 2000, Kirk, O'Brien & Forsyth 2005). A found centre then joins its segment's
// cluster (a thigh with two markers and the hip centre is a cluster for the knee), so the
// fit walks down every chain.
//
// A hinge leaves its centre undetermined along the axis, a joint that barely turns leaves it
// uncertain everywhere: each centre comes with its information matrix, so that a solver trusts
// it as far, and only in the directions, the motion measured.
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "animkit/core/markers.h"
#include "animkit/io/marker_set.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::mocap {

struct JointCentreOptions {
  /// Frames to fit over (0-based, inclusive); last < 0: to the end of the take.
  int first_frame = 0, last_frame = -1;
  int max_frames = 1500;  ///< frames of the range used (evenly spaced)
  /// A centre is kept only if its sphere fit's RMS residual is at most this (skeleton units;
  /// 0: no limit) …
  double max_rms = 0;
  /// … and the markers' directions from it spread at least this much (the largest eigenvalue of
  /// their covariance, a unitless variance: 0.005 is about ±6° of turning).
  double min_spread = 0.005;
};

struct JointCentre {
  int joint = -1;    ///< the skeleton joint at the centre (the child segment's origin)
  int cluster = -1;  ///< the joint of the segment whose cluster frame it is fixed in
  /// World positions, frames × 3 over the whole take (skeleton units); NaN where the cluster's
  /// pose is unknown (fewer than three of its points seen).
  Eigen::MatrixXd positions;
  /// The fit's information about the centre in the cluster's frame (skeleton units⁻²): the
  /// inverse of its covariance, Σ (u − ū)(u − ū)ᵀ / rms² over the markers' directions u from it.
  /// Near 0 along a hinge's axis.
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  /// The cluster's rotation per frame (frames × 4, x y z w; NaN where unknown).
  Eigen::MatrixXd rotations;
  double rms = 0;     ///< sphere-fit residual RMS, skeleton units
  double spread = 0;  ///< the largest eigenvalue of the directions' covariance (unitless)
  int frames = 0;     ///< frames the fit used
  bool valid(int frame) const { return !std::isnan(positions(frame, 0)); }
  /// `information` in world axes at a frame where valid().
  Eigen::Matrix3d information_at(int frame) const;
};

/// The centres of every marked segment's joint that the motion determines, parents first.
/// `columns` as from bind_markers(); markers of weight 0 are left out. Segments between two
/// marked ones that carry no markers (a CMU hip joint's link, a neck) are treated as part of
/// the parent's cluster: the centre found is the child segment's joint.
std::vector<JointCentre> functional_joint_centres(const Skeleton& skeleton, const MarkerSet& set,
                                                  const std::vector<int>& columns, const MarkerTrajectories& markers,
                                                  const JointCentreOptions& options = {});

/// Up to `count` frames of [first, last] (0-based, inclusive) chosen to span the take's range
/// of motion: greedy farthest-point sampling of the marker configurations relative to each
/// frame's centroid (the frames that look least alike), returned in time order.
std::vector<int> diverse_frames(const MarkerTrajectories& markers, const std::vector<int>& columns, int first,
                                int last, int count);

}  // namespace animkit::mocap
