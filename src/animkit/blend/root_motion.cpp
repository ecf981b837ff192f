#include "animkit/blend/root_motion.h"

#include <algorithm>
#include <cmath>

#include "animkit/core/error.h"

namespace animkit::blend {

namespace {
Quat yaw_rotation(float psi) { return Quat(Eigen::AngleAxisf(psi, Vec3::UnitY())); }

// The twist about +Y of a rotation (its heading turn): 2·atan2(q.y, q.w).
float twist_about_y(const Quat& q) { return 2 * std::atan2(q.y(), q.w()); }

// Index i with times[i] <= t < times[i+1] (clamped), and the fraction.
std::pair<size_t, float> locate(const std::vector<float>& times, float t) {
  if (times.size() < 2 || t <= times.front()) return {0, 0.0f};
  if (t >= times.back()) return {times.size() - 1, 0.0f};
  const size_t i = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  return {i, (t - times[i]) / (times[i + 1] - times[i])};
}
}  // namespace

Transform RootMotion::at(float t) const {
  Transform m;
  if (times.empty()) return m;
  const auto [i, u] = locate(times, t);
  const size_t k = std::min(i + 1, times.size() - 1);
  m.translation = offset[i] + u * (offset[k] - offset[i]);
  m.rotation = yaw_rotation(yaw[i] + u * (yaw[k] - yaw[i]));
  return m;
}

Transform RootMotion::apply(float t, const Transform& r) const {
  const Transform m = at(t);
  Transform out = r;
  out.translation = m.rotation * r.translation + m.translation;
  out.rotation = (m.rotation * r.rotation).normalized();
  return out;
}

RootMotion extract_root_motion(const Clip& clip, const Skeleton& skeleton, int root, const std::string& file) {
  const std::string where = "clip \"" + clip.name + "\"";
  if (root < 0) {
    // The joint whose translation keys travel farthest horizontally (parents first on ties;
    // a clip that does not travel: the first joint with a translation track).
    float best = -1;
    for (int j = 0; j < skeleton.size(); ++j)
      for (const Track& tr : clip.tracks) {
        if (tr.target != j || tr.path != TrackPath::Translation || tr.key_count() == 0) continue;
        Eigen::AlignedBox2f box;
        const int stride = tr.interpolation == Interpolation::CubicSpline ? 9 : 3;
        const int offset = tr.interpolation == Interpolation::CubicSpline ? 3 : 0;
        for (int k = 0; k < tr.key_count(); ++k)
          box.extend(Eigen::Vector2f(tr.values[k * stride + offset], tr.values[k * stride + offset + 2]));
        const float travel = box.diagonal().norm();
        if (travel > best) best = travel, root = j;
      }
    if (root < 0) throw InputError(file, where, "no joint has a translation track: there is no root motion to take out");
  }
  if (root >= skeleton.size()) throw InputError(file, where, "the root joint is not in the skeleton");
  RootMotion rm;
  rm.joint = root;
  const Track *tt = nullptr, *rt = nullptr;
  for (const Track& tr : clip.tracks)
    if (tr.target == root) {
      if (tr.path == TrackPath::Translation) tt = &tr;
      if (tr.path == TrackPath::Rotation) rt = &tr;
    }
  for (const Track* tr : {tt, rt})
    if (tr) rm.times.insert(rm.times.end(), tr->times.begin(), tr->times.end());
  std::sort(rm.times.begin(), rm.times.end());
  rm.times.erase(std::unique(rm.times.begin(), rm.times.end()), rm.times.end());
  if (rm.times.empty())
    throw InputError(file, where, "joint \"" + skeleton.names[root] + "\" has no translation or rotation keys");

  const Transform& rest = skeleton.rest[root];
  const size_t n = rm.times.size();
  std::vector<Vec3> translation(n, rest.translation);
  std::vector<Quat> rotation(n, rest.rotation);
  int hint_t = 0, hint_r = 0;
  for (size_t k = 0; k < n; ++k) {
    float v[4];
    if (tt) {
      sample_track(*tt, rm.times[k], hint_t, v);
      translation[k] = Vec3(v[0], v[1], v[2]);
    }
    if (rt) {
      sample_track(*rt, rm.times[k], hint_r, v);
      rotation[k] = Quat(v[3], v[0], v[1], v[2]).normalized();
    }
  }
  // The turn from the first key, about +Y, unwrapped; the in-place root turned back by it and
  // moved to x = z = 0.
  rm.offset.resize(n);
  rm.yaw.resize(n);
  const Quat first_inverse = rotation[0].conjugate();
  Track in_t, in_r;
  in_t.target = in_r.target = root;
  in_t.path = TrackPath::Translation;
  in_r.path = TrackPath::Rotation;
  in_t.width = 3;
  in_r.width = 4;
  in_t.times = in_r.times = rm.times;
  for (size_t k = 0; k < n; ++k) {
    float psi = twist_about_y(rotation[k] * first_inverse);
    if (k > 0) {
      while (psi - rm.yaw[k - 1] > static_cast<float>(M_PI)) psi -= 2 * static_cast<float>(M_PI);
      while (psi - rm.yaw[k - 1] < -static_cast<float>(M_PI)) psi += 2 * static_cast<float>(M_PI);
    }
    rm.yaw[k] = psi;
    const Quat turn = yaw_rotation(psi);
    const Vec3 local(0, translation[k].y(), 0);  // the in-place root's translation
    rm.offset[k] = translation[k] - turn * local;
    rm.offset[k].y() = 0;
    Quat r = (turn.conjugate() * rotation[k]).normalized();
    if (k > 0) {
      const float* prev = &in_r.values[(k - 1) * 4];
      if (prev[0] * r.x() + prev[1] * r.y() + prev[2] * r.z() + prev[3] * r.w() < 0) r.coeffs() = -r.coeffs();
    }
    in_t.values.insert(in_t.values.end(), {local.x(), local.y(), local.z()});
    in_r.values.insert(in_r.values.end(), {r.x(), r.y(), r.z(), r.w()});
  }
  rm.in_place.name = clip.name;
  rm.in_place.sample_period = clip.sample_period;
  for (const Track& tr : clip.tracks)
    if (!(tr.target == root && (tr.path == TrackPath::Translation || tr.path == TrackPath::Rotation)))
      rm.in_place.tracks.push_back(tr);
  rm.in_place.tracks.push_back(std::move(in_t));
  rm.in_place.tracks.push_back(std::move(in_r));
  return rm;
}

}  // namespace animkit::blend
