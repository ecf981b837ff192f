#pragma once
// A crossfade from one looping clip into another: the two layers' weights and clip times at
// each moment of the fade, for a BlendingJob. With `sync`, the two cycles are kept in phase
// (a walk and a run both at their left foot's contact) by warping their playback rates, as
// three.js's crossFadeTo(…, warp = true) does: each clip's rate ramps linearly over the fade
// from the speed that matches the other's cycle to its own.
#include "animkit/clips/clip.h"

namespace animkit::blend {

struct CrossfadeState {
  float from_time = 0, to_time = 0;     ///< clip-local times to sample (each looped into its clip)
  float from_weight = 1, to_weight = 0;  ///< linear over the fade, summing to 1
  float phase = 0;                       ///< with sync: the common phase in cycles (fraction of a cycle)
};

class Crossfade {
 public:
  /// Fades `from` (playing at clip time `from_start` when the fade begins) into `to` over
  /// `duration` seconds (> 0). Without sync, `to` starts at its start time and both play at
  /// normal speed; with sync, `to` starts at the phase `from` is at (plus `phase_offset`
  /// cycles) and both keep that common phase. Throws std::invalid_argument for a duration that
  /// is not positive and finite or clips without a duration.
  Crossfade(const Clip& from, const Clip& to, float from_start, float duration, bool sync, float phase_offset = 0);
  /// The state `elapsed` seconds after the fade began (after `duration`: the target alone,
  /// playing on at its own speed).
  CrossfadeState at(float elapsed) const;

 private:
  float from_begin_, from_length_, to_begin_, to_length_;
  float from_start_, duration_, phase0_, phase_offset_;
  bool sync_;
};

}  // namespace animkit::blend
