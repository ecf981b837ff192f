#include "animkit/blend/blending_job.h"

#include <cmath>

namespace animkit::blend {

namespace {
bool finite_nonnegative(float w) { return std::isfinite(w) && w >= 0; }

bool valid_layer(const BlendingLayer& l, size_t n) {
  if (l.pose.size() != n || !finite_nonnegative(l.weight)) return false;
  if (!l.joint_weights.empty()) {
    if (l.joint_weights.size() != n) return false;
    for (float w : l.joint_weights)
      if (!finite_nonnegative(w)) return false;
  }
  return true;
}

float joint_weight(const BlendingLayer& l, size_t j) {
  return l.joint_weights.empty() ? l.weight : l.weight * l.joint_weights[j];
}

// Quaternions as x, y, z, w in float, Eigen's storage order.
inline float dot4(const Quat& a, const Quat& b) {
  return a.x() * b.x() + a.y() * b.y() + a.z() * b.z() + a.w() * b.w();
}

// slerp(a, b, t) along the shorter arc (three.js's Quaternion.slerpFlat: linear, then
// normalised, when the two are nearly equal).
Quat slerp_short(const Quat& a, Quat b, float t) {
  float c = dot4(a, b);
  if (c < 0) {
    b.coeffs() = -b.coeffs();
    c = -c;
  }
  float s0 = 1 - t, s1 = t;
  const float sq = 1 - c * c;
  if (sq > 1.1920929e-07f) {
    const float s = std::sqrt(sq), angle = std::atan2(s, c);
    s0 = std::sin(s0 * angle) / s;
    s1 = std::sin(s1 * angle) / s;
  }
  Quat r;
  r.coeffs() = s0 * a.coeffs() + s1 * b.coeffs();
  if (!(sq > 1.1920929e-07f)) r.normalize();
  return r;
}

Quat normalized_or_identity(const Quat& q) {
  const float n2 = q.coeffs().squaredNorm();
  if (!(n2 > 1e-30f) || !std::isfinite(n2)) return Quat::Identity();
  Quat r;
  r.coeffs() = q.coeffs() / std::sqrt(n2);
  return r;
}

void run_nlerp(const BlendingJob& job, std::vector<float>& acc) {
  const size_t n = job.rest.size();
  Transform* out = job.output.data();
  for (size_t j = 0; j < n; ++j) {
    out[j].translation.setZero();
    out[j].rotation.coeffs().setZero();
    out[j].scale.setZero();
    acc[j] = 0;
  }
  for (const BlendingLayer& l : job.layers) {
    if (l.weight <= 0) continue;
    const Transform* in = l.pose.data();
    const float* mask = l.joint_weights.empty() ? nullptr : l.joint_weights.data();
    for (size_t j = 0; j < n; ++j) {
      const float w = mask ? l.weight * mask[j] : l.weight;
      // Into the hemisphere of the sum so far (the first layer's sum is 0: as it is).
      const float sw = std::copysign(w, dot4(out[j].rotation, in[j].rotation));
      out[j].translation += w * in[j].translation;
      out[j].rotation.coeffs() += sw * in[j].rotation.coeffs();
      out[j].scale += w * in[j].scale;
      acc[j] += w;
    }
  }
  const float threshold = job.threshold;
  for (size_t j = 0; j < n; ++j) {
    const float a = acc[j];
    if (a < threshold) {
      const float r = threshold - a;
      const Transform& rest = job.rest[j];
      const float sr = std::copysign(r, dot4(out[j].rotation, rest.rotation));
      out[j].translation += r * rest.translation;
      out[j].rotation.coeffs() += sr * rest.rotation.coeffs();
      out[j].scale += r * rest.scale;
    }
    const float inv = 1 / std::max(a, threshold);
    out[j].translation *= inv;
    out[j].scale *= inv;
    out[j].rotation = normalized_or_identity(out[j].rotation);
  }
}

void run_slerp(const BlendingJob& job, std::vector<float>& acc) {
  const size_t n = job.rest.size();
  Transform* out = job.output.data();
  for (size_t j = 0; j < n; ++j) acc[j] = 0;
  for (const BlendingLayer& l : job.layers) {
    if (l.weight <= 0) continue;
    for (size_t j = 0; j < n; ++j) {
      const float w = joint_weight(l, j);
      if (!(w > 0)) continue;
      const Transform& in = l.pose[j];
      if (acc[j] == 0) {
        out[j] = in;
      } else {
        const float m = w / (acc[j] + w);
        out[j].translation += m * (in.translation - out[j].translation);
        out[j].scale += m * (in.scale - out[j].scale);
        out[j].rotation = slerp_short(out[j].rotation, in.rotation, m);
      }
      acc[j] += w;
    }
  }
  const float threshold = job.threshold;
  for (size_t j = 0; j < n; ++j) {
    const Transform& rest = job.rest[j];
    if (acc[j] == 0) {
      out[j] = rest;
    } else if (acc[j] < threshold) {
      const float m = (threshold - acc[j]) / threshold;
      out[j].translation += m * (rest.translation - out[j].translation);
      out[j].scale += m * (rest.scale - out[j].scale);
      out[j].rotation = slerp_short(out[j].rotation, rest.rotation, m);
    }
    out[j].rotation = normalized_or_identity(out[j].rotation);
  }
}

void run_additive(const BlendingJob& job) {
  const size_t n = job.rest.size();
  Transform* out = job.output.data();
  const bool slerp = job.rotation == RotationBlend::Slerp;
  for (const BlendingLayer& l : job.additive_layers) {
    if (l.weight <= 0) continue;
    for (size_t j = 0; j < n; ++j) {
      const float w = joint_weight(l, j);
      if (!(w > 0)) continue;
      const Transform& d = l.pose[j];
      out[j].translation += w * d.translation;
      out[j].scale = out[j].scale.cwiseProduct(Vec3::Ones() + w * (d.scale - Vec3::Ones()));
      Quat part;
      if (slerp) {
        part = slerp_short(Quat::Identity(), d.rotation, w);
      } else {
        // nlerp(1, Δq, w) on the identity's hemisphere.
        Quat q = d.rotation;
        if (q.w() < 0) q.coeffs() = -q.coeffs();
        part.coeffs() = w * q.coeffs();
        part.w() += 1 - w;
        part = normalized_or_identity(part);
      }
      out[j].rotation = normalized_or_identity(out[j].rotation * part);
    }
  }
}
}  // namespace

bool BlendingJob::validate() const {
  const size_t n = rest.size();
  if (!context || output.size() != n || !(threshold > 0) || !std::isfinite(threshold)) return false;
  for (const BlendingLayer& l : layers)
    if (!valid_layer(l, n)) return false;
  for (const BlendingLayer& l : additive_layers)
    if (!valid_layer(l, n)) return false;
  return true;
}

bool BlendingJob::run() const {
  if (!validate()) return false;
  std::vector<float>& acc = context->accumulated;
  if (acc.size() < rest.size()) acc.resize(rest.size());
  if (rotation == RotationBlend::Slerp)
    run_slerp(*this, acc);
  else
    run_nlerp(*this, acc);
  run_additive(*this);
  return true;
}

}  // namespace animkit::blend
