#pragma once
// The batch solve: a tracked take refined over windows of frames at once. Each window is one
// sparse nonlinear least-squares problem (Ceres Solver) over the poses of its frames: every
// visible marker of every frame (robust Cauchy loss, as the per-frame solve), the angular
// acceleration of every joint and the linear acceleration of the root between consecutive
// frames, and a weak pull towards the per-frame answer for what the markers cannot see. It
// trades a little marker fit for motion without frame-to-frame jitter, which the per-frame solve
// cannot do: it never sees the next frame.
#include "animkit/mocap/tracker.h"

namespace animkit::mocap {

struct SmootherOptions {
  /// The defaults below in skeleton units of `metres_per_unit` metres: marker noise 5 mm, Cauchy
  /// scale 2 cm, root acceleration 20 m/s² (the values animkit solve --smooth uses).
  static SmootherOptions for_units(double metres_per_unit) {
    SmootherOptions o;
    o.marker_sigma = 0.005 / metres_per_unit;
    o.robust_scale = 0.02 / metres_per_unit;
    o.root_accel_sigma = 20 / metres_per_unit;
    return o;
  }

  int window = 120;             ///< frames per problem (the first two held from the previous window)
  double marker_sigma = 0.005;  ///< expected marker noise, skeleton units
  double robust_scale = 0.02;   ///< Cauchy scale of the marker residuals, skeleton units
  /// Expected accelerations (1 standard deviation): joint rotations in rad/s², the root's
  /// translation in skeleton units/s². Larger: closer to the per-frame answer; smaller: smoother.
  double angular_accel_sigma = 400;
  double root_accel_sigma = 20;
  double stay_sigma = 0.2;  ///< rad: the pull towards the per-frame rotation
  int max_iterations = 30;  ///< Ceres iterations per window
  /// Threads (0: every hardware thread): the take is cut into that many consecutive parts, each
  /// a chain of windows on its own thread (Ceres itself single-threaded: a window is too small
  /// for its threads to pay), then one window across every seam joins the parts. Takes shorter
  /// than four windows per part use fewer.
  int threads = 1;
};

struct SmootherReport {
  int windows = 0;
  int unconverged_windows = 0;  ///< stopped at the iteration limit (their frames still improved)
  int rejected_windows = 0;     ///< refused (not finite): their frames keep the per-frame solve
  double seconds = 0;
  double rms_before = 0, rms_after = 0;  ///< mean over frames of the frame's marker RMS, skeleton units
};

/// Refines `take` (from track_take with `tracker`) in place: configurations, frame reports,
/// statistics and clip. `markers` in skeleton units and Y-up, as for track_take.
/// `progress` (if set) is called with the frames done after each window.
void smooth_take(Tracker& tracker, const MarkerTrajectories& markers, TakeResult& take,
                 const SmootherOptions& options = {}, SmootherReport* report = nullptr,
                 const std::function<void(int)>& progress = {});

}  // namespace animkit::mocap
