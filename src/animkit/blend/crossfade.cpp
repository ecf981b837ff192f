#include "animkit/blend/crossfade.h"

#include <cmath>
#include <stdexcept>

namespace animkit::blend {

namespace {
float wrap(float begin, float length, float t) { return begin + (t - begin) - length * std::floor((t - begin) / length); }
}  // namespace

Crossfade::Crossfade(const Clip& from, const Clip& to, float from_start, float duration, bool sync, float phase_offset)
    : from_begin_(from.start_time()),
      from_length_(from.duration()),
      to_begin_(to.start_time()),
      to_length_(to.duration()),
      from_start_(from_start),
      duration_(duration),
      phase_offset_(phase_offset),
      sync_(sync) {
  if (!(duration > 0) || !std::isfinite(duration)) throw std::invalid_argument("crossfade duration must be positive");
  if (!(from_length_ > 0) || !(to_length_ > 0)) throw std::invalid_argument("crossfade clips must have a duration");
  phase0_ = (from_start - from_begin_) / from_length_;
}

CrossfadeState Crossfade::at(float elapsed) const {
  CrossfadeState s;
  const float e = std::max(0.0f, elapsed);
  const float w = std::min(1.0f, e / duration_);
  s.to_weight = w;
  s.from_weight = 1 - w;
  if (!sync_) {
    s.from_time = wrap(from_begin_, from_length_, from_start_ + e);
    s.to_time = wrap(to_begin_, to_length_, to_begin_ + e);
    return s;
  }
  // Cycles per second ramp linearly from the source's (1/D_from) to the target's (1/D_to)
  // over the fade (three.js's warp), then stay at the target's.
  const double rf = 1.0 / from_length_, rt = 1.0 / to_length_, T = duration_;
  const double in_fade = std::min<double>(e, T);
  double phase = phase0_ + rf * in_fade + (rt - rf) * in_fade * in_fade / (2 * T);
  if (e > T) phase += rt * (e - T);
  s.phase = static_cast<float>(phase - std::floor(phase));
  s.from_time = from_begin_ + s.phase * from_length_;
  const double to_phase = phase + phase_offset_;
  s.to_time = to_begin_ + static_cast<float>(to_phase - std::floor(to_phase)) * to_length_;
  return s;
}

}  // namespace animkit::blend
