#pragma once
// Clips: sets of keyframed tracks, each driving one joint's translation, rotation or scale,
// or a node's morph weights. Samplers follow glTF 2.0 (STEP, LINEAR with slerp for rotations,
// CUBICSPLINE Hermite with tangents scaled by the key interval).
#include <span>
#include <string>
#include <vector>

#include "animkit/core/transform.h"

namespace animkit {

enum class Interpolation { Step, Linear, CubicSpline };
enum class TrackPath { Translation, Rotation, Scale, Weights };

const char* to_string(Interpolation i);
const char* to_string(TrackPath p);

/// One animated property. Values are float, `width` components per element (3 for
/// translation/scale, 4 for rotation as x,y,z,w, the morph-target count for weights).
/// LINEAR and STEP store one element per key; CUBICSPLINE stores three per key, in glTF's
/// order: in-tangent, value, out-tangent.
struct Track {
  int target = -1;  ///< joint index (T/R/S) or joint index of the node whose morph weights move
  TrackPath path = TrackPath::Translation;
  Interpolation interpolation = Interpolation::Linear;
  int width = 3;
  std::vector<float> times;   ///< strictly increasing, finite
  std::vector<float> values;  ///< times.size() × width (× 3 for CUBICSPLINE)

  int key_count() const { return static_cast<int>(times.size()); }
  /// Throws InputError (where = `where`) for empty, non-finite or non-increasing times or a
  /// value count that does not match.
  void validate(const std::string& file, const std::string& where) const;
};

struct Clip {
  std::string name;
  std::vector<Track> tracks;
  double sample_period = 0;  ///< seconds per frame for frame-based sources (BVH), else 0; key f is at float(f · sample_period)

  /// First and last key time over all tracks (0, 0 for an empty clip).
  float start_time() const;
  float end_time() const;
  float duration() const { return end_time() - start_time(); }
};

/// Per-track key hints for forward playback: each sample starts its key search where the
/// previous one ended, so playing forward is O(1) per track amortised. One cursor per playing
/// instance; it belongs to one clip (reset() when switching clips).
struct SamplingCursor {
  std::vector<int> keys;
  void reset(const Clip& clip) { keys.assign(clip.tracks.size(), 0); }
};

/// How times outside a clip's range are handled.
enum class Extrapolation {
  Clamp,  ///< before a track's first key: its first key; after its last key: its last key
  Loop,   ///< wrap the time into [start_time, end_time] of the clip, then clamp per track
};

/// Wraps a time into the clip's range for Loop, passes it through for Clamp.
float clip_local_time(const Clip& clip, float t, Extrapolation mode);

/// Samples every track of `clip` at time `t` into `locals` (indexed by joint; tracks overwrite
/// the components they drive, the rest are left as given) and `weights` (indexed by joint;
/// each entry resized to the track's width when a weights track drives it; may be empty if the
/// clip has no weights tracks). `cursor` must have been reset for this clip.
void sample_clip(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor,
                 std::span<Transform> locals, std::span<std::vector<float>> weights);

/// Samples one track at time t into `out` (width floats); `key_hint` is read and updated.
void sample_track(const Track& track, float t, int& key_hint, float* out);

}  // namespace animkit
