#pragma once
// Clips: sets of keyframed tracks, each driving one joint's translation, rotation or scale,
// or a node's morph weights. Samplers follow glTF 2.0 (STEP, LINEAR with slerp for rotations,
// CUBICSPLINE Hermite with tangents scaled by the key interval).
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "animkit/core/soa_pose.h"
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
  double sample_period =
      0;  ///< seconds per frame for frame-based sources (BVH), else 0; key f is at float(f · sample_period)

  /// First and last key time over all tracks (0, 0 for an empty clip).
  float start_time() const;
  float end_time() const;
  float duration() const { return end_time() - start_time(); }
};

/// How times outside a clip's range are handled.
enum class Extrapolation {
  Clamp,  ///< before a track's first key: its first key; after its last key: its last key
  Loop,   ///< wrap the time into [start_time, end_time] of the clip, then clamp per track
};

class SamplingCursor;
namespace detail {
struct PreparedClip;  // clips/clip_sampler.cpp
void sample_prepared(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, std::span<Transform> locals,
                     std::span<std::vector<float>> weights, bool avx512);
void sample_prepared(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, SoaPose& locals,
                     std::span<std::vector<float>> weights, bool avx512);
}  // namespace detail

/// Playback state of one clip instance (one cursor per playing instance; it belongs to one
/// clip). reset(clip) prepares it: the LINEAR and STEP translation/rotation/scale tracks are
/// copied into a structure-of-arrays layout, like ozz-animation's runtime animation — their keys
/// sorted by the time at which playback needs them, and the cursor holding the two keys around
/// the current time for every track in blocks of 16 tracks — so that sample_clip interpolates 16
/// tracks at a time with vector code and no per-track branch, and playing forward only reads the
/// keys that come into use. Other tracks (CUBICSPLINE, morph weights) keep a per-track key hint.
/// Any sequence of times is allowed (seeking back, jumping, looping): the result depends only on
/// the time, never on the cursor's history.
///
/// sample_clip re-prepares the cursor by itself when it is given a different Clip object (or the
/// clip's track list was reallocated or resized). After editing a clip's keys in place, call
/// reset(clip) again: the cursor works from its copy of the keys.
class SamplingCursor {
 public:
  void reset(const Clip& clip);

 private:
  friend void sample_clip_reference(const Clip&, float, Extrapolation, SamplingCursor&, std::span<Transform>,
                                    std::span<std::vector<float>>);
  friend void detail::sample_prepared(const Clip&, float, Extrapolation, SamplingCursor&, std::span<Transform>,
                                      std::span<std::vector<float>>, bool);
  friend void detail::sample_prepared(const Clip&, float, Extrapolation, SamplingCursor&, SoaPose&,
                                      std::span<std::vector<float>>, bool);
  std::vector<int> keys_;  // per-track key hints of the tracks sampled track by track
  // The prepared clip (immutable, shared by copies of this cursor) and the per-instance SoA
  // state (two keys per track and the read position in each sorted key stream).
  std::shared_ptr<const detail::PreparedClip> prepared_;
  std::vector<float> state_;
  size_t stream_pos_[2] = {0, 0};
  float last_time_ = 0;
  bool positioned_ = false;
};

namespace detail {
/// Loop's wrap of t into [start, start + duration] (the end shows the last key).
float wrap_time(float start, float duration, float t);
/// A quaternion (x, y, z, w) scaled to unit length; the zero quaternion becomes the identity.
void normalize4(float* q);
/// One track sampled at clip-local time u (sample_track, `hint` its key hint) into the
/// component of `locals` or the entry of `weights` it drives: the track-by-track path.
void apply_track(const Track& tr, float u, int& hint, std::span<Transform> locals,
                 std::span<std::vector<float>> weights);
}  // namespace detail

/// Wraps a time into the clip's range for Loop, passes it through for Clamp.
float clip_local_time(const Clip& clip, float t, Extrapolation mode);

/// Samples every track of `clip` at time `t` into `locals` (indexed by joint; tracks overwrite
/// the components they drive, the rest are left as given) and `weights` (indexed by joint;
/// each entry resized to the track's width when a weights track drives it; may be empty if the
/// clip has no weights tracks); a track driving a joint beyond either is skipped. `cursor` is prepared for `clip` on first use (see
/// SamplingCursor); a warm cursor makes sampling allocate nothing.
void sample_clip(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, std::span<Transform> locals,
                 std::span<std::vector<float>> weights);

/// The same into a structure-of-arrays pose (core/soa_pose.h), which must have a joint for
/// every track's target: the blocks of 16 tracks that drive 16 consecutive joints' same property
/// (a clip animating every joint, the usual case) are written with one vector store per number,
/// so that the pose goes on to blend::SoaBlendingJob with no conversion. Same results as the
/// Transform overload, bit for bit.
void sample_clip(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, SoaPose& locals,
                 std::span<std::vector<float>> weights);

/// The reference sampler: samples `clip` track by track with sample_track (same contract and
/// results, to float rounding, as sample_clip, which is tested against it). It does not prepare
/// the cursor (only its `keys` hints are used), so it is also the cheaper way to sample a clip
/// once at a single time.
void sample_clip_reference(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor,
                           std::span<Transform> locals, std::span<std::vector<float>> weights);

namespace detail {
/// Test hooks: sample_clip with the kernels chosen explicitly (avx512 = false: the portable
/// ones, which non-AVX-512 CPUs run), and whether sample_clip runs the AVX-512 ones here.
void sample_prepared(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, std::span<Transform> locals,
                     std::span<std::vector<float>> weights, bool avx512);
void sample_prepared(const Clip& clip, float t, Extrapolation mode, SamplingCursor& cursor, SoaPose& locals,
                     std::span<std::vector<float>> weights, bool avx512);
bool sampler_uses_avx512();
}  // namespace detail

/// Samples one track at time t into `out` (width floats); `key_hint` is read and updated.
void sample_track(const Track& track, float t, int& key_hint, float* out);

}  // namespace animkit
