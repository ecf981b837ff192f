#include "animkit/procedural/simulate.h"

#include <cmath>

#include "animkit/clips/clip.h"
#include "animkit/core/error.h"
#include "animkit/procedural/node_constraint.h"
#include "animkit/skeleton/skeleton.h"

namespace animkit::procedural {
namespace {
// A rotation key at time t, on the hemisphere of the key before (so that LINEAR takes the
// short way).
void append_rotation(Track& tr, float t, Quat q) {
  if (tr.values.size() >= 4) {
    const float* p = &tr.values[tr.values.size() - 4];
    if (p[0] * q.x() + p[1] * q.y() + p[2] * q.z() + p[3] * q.w() < 0) q.coeffs() = -q.coeffs();
  }
  tr.times.push_back(t);
  tr.values.insert(tr.values.end(), {q.x(), q.y(), q.z(), q.w()});
}
}  // namespace

Clip bake_springs(const Scene& scene, const SpringBoneModel& model, const Clip* clip, const SimulateOptions& o) {
  const Skeleton& s = scene.skeleton;
  if (!(o.fps > 0) || !(o.fps <= 10000)) throw InputError("", "--fps", "must be a number above 0, at most 10000");
  if (!(o.warmup >= 0) || !(o.warmup <= 3600)) throw InputError("", "--warmup", "must be from 0 to 3600 seconds");
  double duration = o.duration > 0 ? o.duration : clip ? clip->duration() : 0;
  if (!(o.duration >= 0) || !std::isfinite(o.duration) || !(duration > 0) || duration > 1e6)
    throw InputError("", "--duration",
                     clip ? "must be a positive number of seconds (at most 1e6)"
                          : "the scene has no clip: give a positive --duration to simulate its rest pose");
  const long frames = std::lround(duration * o.fps) + 1;
  if (static_cast<double>(frames) * std::max<size_t>(model.bones.size() + scene.constraints.size(), 1) > 64e6)
    throw InputError("", "--fps",
                     std::to_string(frames) + " frames of " + std::to_string(model.bones.size()) +
                         " spring bones and " + std::to_string(scene.constraints.size()) +
                         " constrained nodes is more than 64 million keys: lower --fps or --duration");
  const float start = clip ? clip->start_time() : 0;
  Clip out;
  out.name = !o.name.empty() ? o.name : clip ? clip->name : "springs";
  // The joints whose rotations are baked: the constrained ones (evaluated first each frame) and
  // the spring bones.
  const NodeConstraintModel constraints(scene);
  std::vector<int> baked;
  std::vector<char> spring(s.size(), 0);
  for (const NodeConstraintModel::Constraint& c : constraints.constraints)
    if (!spring[c.joint]) spring[c.joint] = 1, baked.push_back(c.joint);
  for (const SpringBoneModel::Bone& b : model.bones)
    if (!spring[b.joint]) spring[b.joint] = 1, baked.push_back(b.joint);
  // Past the clip's end (it loops) the body is baked too, at the same keys: the clip's own
  // tracks would stop where it ends.
  const bool bake_body =
      clip && o.extrapolation == Extrapolation::Loop && duration > clip->duration() + 0.5 / o.fps;
  std::vector<std::pair<int, int>> body;  // (joint, path) of the body tracks baked
  std::vector<size_t> baked_body;         // their indices in out.tracks
  if (clip)
    for (const Track& tr : clip->tracks) {
      if (tr.path == TrackPath::Rotation && tr.target >= 0 && tr.target < s.size() && spring[tr.target]) continue;
      if (!bake_body || tr.path == TrackPath::Weights || tr.target < 0 || tr.target >= s.size()) {
        out.tracks.push_back(tr);
        continue;
      }
      const std::pair<int, int> key{tr.target, static_cast<int>(tr.path)};
      if (std::find(body.begin(), body.end(), key) != body.end()) continue;
      body.push_back(key);
      Track baked;
      baked.target = tr.target;
      baked.path = tr.path;
      baked.width = tr.path == TrackPath::Rotation ? 4 : 3;
      baked_body.push_back(out.tracks.size());
      out.tracks.push_back(std::move(baked));
    }
  const size_t first = out.tracks.size();
  for (int joint : baked) {
    Track tr;
    tr.target = joint;
    tr.path = TrackPath::Rotation;
    tr.width = 4;
    tr.times.reserve(frames);
    tr.values.reserve(4 * frames);
    out.tracks.push_back(std::move(tr));
  }
  std::vector<Transform> locals(s.rest);
  std::vector<std::vector<float>> weights(s.size());
  std::vector<Mat4> local_m(s.size()), world(s.size());
  SamplingCursor cursor;
  SpringBoneState state;
  const double dt = 1 / o.fps;
  auto pose = [&](float t) {
    std::copy(s.rest.begin(), s.rest.end(), locals.begin());
    if (clip) sample_clip(*clip, t, o.extrapolation, cursor, locals, weights);
    local_matrices(locals, local_m);
    local_to_model(s.parents, local_m, world);
    apply_constraints(constraints, locals, world);
  };
  for (long f = 0; f < frames; ++f) {
    const float t = static_cast<float>(start + f / o.fps);
    pose(t);
    if (f == 0) {
      // Warm-up steps all run on the first frame: posed once, restored before each step.
      const std::vector<Transform> locals0 = locals;
      const std::vector<Mat4> world0 = world;
      reset(model, state, locals, world);
      for (long w = 0, n = std::lround(o.warmup * o.fps); w < n; ++w) {
        step(model, state, dt, locals, world);
        locals = locals0;
        world = world0;
      }
    }
    for (size_t k : baked_body) {
      Track& tr = out.tracks[k];
      const Transform& x = locals[tr.target];
      if (tr.path == TrackPath::Rotation) {
        append_rotation(tr, t, x.rotation);
        continue;
      }
      const Vec3& v = tr.path == TrackPath::Translation ? x.translation : x.scale;
      tr.times.push_back(t);
      tr.values.insert(tr.values.end(), {v.x(), v.y(), v.z()});
    }
    step(model, state, dt, locals, world);
    for (size_t i = 0; i < baked.size(); ++i) {
      Track& tr = out.tracks[first + i];
      if (f > 0 && !(t > tr.times.back()))
        throw InputError("", "--fps", "the frame rate is too high for the clip's times in single precision");
      append_rotation(tr, t, locals[baked[i]].rotation);
    }
  }
  for (size_t i = first; i < out.tracks.size(); ++i)
    for (float v : out.tracks[i].values)
      if (!std::isfinite(v)) throw InputError(scene.source, "springs", "the simulation gave a non-finite rotation");
  out.sample_period = dt;
  return out;
}

}  // namespace animkit::procedural
