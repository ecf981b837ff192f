// Foot contacts, foot sliding and the limb IK after a transfer (retarget.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "animkit/ik/skeleton_ik.h"
#include "world_pose.h"

namespace animkit::retarget {

using detail::bone_pair;
using detail::leg_lengths;
using detail::Qd;
using detail::V3;
using detail::WorldPose;

std::vector<FootContacts> detect_foot_contacts(const Scene& source, const Clip& clip, const BoneMap& map,
                                               const std::vector<float>& times) {
  const Skeleton& ss = source.skeleton;
  WorldPose rest, pose;
  rest.compute(ss, ss.rest);
  std::vector<FootContacts> feet;
  std::vector<double> legs;
  for (const char* side : {"left", "right"}) {
    const auto [s, t] = bone_pair(map, std::string(side) + "Foot");
    const auto [st, tt] = bone_pair(map, std::string(side) + "Toes");
    const double leg = detail::leg_length(map, side, rest, true);
    if (s < 0 || !(leg > 0)) continue;
    feet.push_back({std::string(side) + "Foot", s, t, st, tt, std::vector<unsigned char>(times.size(), 0)});
    legs.push_back(leg);
  }
  if (feet.empty() || times.empty()) return feet;
  const size_t n = times.size();
  // Per foot: the ankle's path and the toe's.
  std::vector<std::array<std::vector<V3>, 2>> path(feet.size());
  for (auto& p : path) p[0].resize(n), p[1].resize(n);
  std::vector<Transform> locals(ss.rest);
  std::vector<std::vector<float>> weights(ss.size());  // morph weights sampled, unused
  SamplingCursor cursor;
  for (size_t f = 0; f < n; ++f) {
    std::copy(ss.rest.begin(), ss.rest.end(), locals.begin());
    sample_clip(clip, times[f], Extrapolation::Clamp, cursor, locals, weights);
    pose.compute(ss, locals);
    for (size_t i = 0; i < feet.size(); ++i) {
      path[i][0][f] = pose.pos[feet[i].source];
      path[i][1][f] = pose.pos[feet[i].toe_source >= 0 ? feet[i].toe_source : feet[i].source];
    }
  }
  // Low (within 5% of the leg above the lowest it gets) and slow (35% of the leg per second).
  auto still = [&](const std::vector<V3>& p, double leg, std::vector<unsigned char>& out) {
    double floor = p[0].y();
    for (const V3& q : p) floor = std::min(floor, q.y());
    out.assign(n, 0);
    for (size_t f = 0; f < n; ++f) {
      const size_t a = f > 0 ? f - 1 : f, b = f + 1 < n ? f + 1 : f;
      const double dt = static_cast<double>(times[b]) - times[a];
      V3 d = p[b] - p[a];
      d.y() = 0;
      const double speed = dt > 0 ? d.norm() / dt : 0;
      out[f] = p[f].y() - floor <= 0.05 * leg && speed <= 0.35 * leg;
    }
  };
  std::vector<unsigned char> ankle, toe;
  for (size_t i = 0; i < feet.size(); ++i) {
    still(path[i][0], legs[i], ankle);
    still(path[i][1], legs[i], toe);
    std::vector<unsigned char>& c = feet[i].contact;
    for (size_t f = 0; f < n; ++f) c[f] = ankle[f] ? 1 : (feet[i].toe_source >= 0 && toe[f] ? 2 : 0);
    // Fill short gaps (with the anchor before them), then drop short contacts.
    for (size_t f = 0; f < n;) {
      size_t e = f;
      while (e < n && c[e] == 0) ++e;
      if (e > f && f > 0 && e < n && e - f < 3) std::fill(c.begin() + f, c.begin() + e, c[f - 1]);
      f = e > f ? e : f + 1;
    }
    for (size_t f = 0; f < n;) {
      size_t e = f;
      while (e < n && c[e] != 0) ++e;
      if (e > f && e - f < 3) std::fill(c.begin() + f, c.begin() + e, 0);
      f = e > f ? e : f + 1;
    }
  }
  return feet;
}

std::vector<FootSliding> foot_sliding(const Scene& source, const Clip& source_clip, const Scene& target,
                                      const Clip& target_clip, const BoneMap& map, const std::vector<float>& times,
                                      const std::vector<FootContacts>& contacts) {
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  auto positions = [](const Skeleton& s, const std::vector<Transform>& locals, std::vector<Mat4>& lm,
                      std::vector<Mat4>& wm) {
    lm.resize(s.size());
    wm.resize(s.size());
    local_matrices(locals, lm);
    local_to_model(s.parents, lm, wm);
  };
  WorldPose src_rest, tgt_rest;
  src_rest.compute(ss, ss.rest);
  tgt_rest.compute(ts, ts.rest);
  std::vector<FootSliding> out;
  for (const FootContacts& c : contacts) {
    const std::string side = c.bone.substr(0, c.bone.size() - 4);
    const auto [ls, lt] = leg_lengths(map, side, src_rest, tgt_rest);
    out.push_back({c.bone, 0, 0, 0});
    if (!(ls > 0 && lt > 0) || c.target < 0) continue;
    std::vector<Transform> sl(ss.rest), tl(ts.rest);
    std::vector<std::vector<float>> weights(std::max(ss.size(), ts.size()));  // morph weights sampled, unused
    SamplingCursor cs, ct;
    std::vector<Mat4> lm, sw, tw;
    Eigen::Vector3f prev_s = Eigen::Vector3f::Zero(), prev_t = Eigen::Vector3f::Zero();
    double sum_s = 0, sum_t = 0;
    for (size_t f = 0; f < times.size() && f < c.contact.size(); ++f) {
      std::copy(ss.rest.begin(), ss.rest.end(), sl.begin());
      std::copy(ts.rest.begin(), ts.rest.end(), tl.begin());
      sample_clip_reference(source_clip, times[f], Extrapolation::Clamp, cs, sl, weights);
      sample_clip_reference(target_clip, times[f], Extrapolation::Clamp, ct, tl, weights);
      positions(ss, sl, lm, sw);
      positions(ts, tl, lm, tw);
      // The anchor: the ankle, or the toe while only the toe stands.
      const bool on_toe = c.contact[f] == 2 && c.toe_source >= 0 && c.toe_target >= 0;
      const int js = on_toe ? c.toe_source : c.source, jt = on_toe ? c.toe_target : c.target;
      const Eigen::Vector3f ps = sw[js].block<3, 1>(0, 3), pt = tw[jt].block<3, 1>(0, 3);
      if (f > 0 && c.contact[f] && c.contact[f] == c.contact[f - 1]) {
        const double dt = static_cast<double>(times[f]) - times[f - 1];
        Eigen::Vector3f ds = ps - prev_s, dq = pt - prev_t;
        ds.y() = dq.y() = 0;
        if (dt > 0) {
          sum_s += ds.norm() / dt / ls;
          sum_t += dq.norm() / dt / lt;
          ++out.back().frames;
        }
      }
      prev_s = ps;
      prev_t = pt;
    }
    if (out.back().frames > 0) {
      out.back().source = sum_s / out.back().frames;
      out.back().target = sum_t / out.back().frames;
    }
  }
  return out;
}

namespace {
// The retargeted clip's pose at key f (one key per frame on every track it has).
void pose_at(const Skeleton& ts, const Clip& clip, size_t f, std::vector<Transform>& locals) {
  std::copy(ts.rest.begin(), ts.rest.end(), locals.begin());
  for (const Track& tr : clip.tracks) {
    const float* v = &tr.values[f * tr.width];
    if (tr.path == TrackPath::Rotation)
      locals[tr.target].rotation = Quat(v[3], v[0], v[1], v[2]).normalized();
    else if (tr.path == TrackPath::Translation)
      locals[tr.target].translation = Vec3(v[0], v[1], v[2]);
  }
}

}  // namespace

// Feet pinned at their contacts, hands put where the source's are: one IK solve per frame that
// needs one, on the limbs' three joints (everything else locked), written back into the clip.
void detail::apply_limb_ik(const Scene& source, const Clip& clip, const Scene& target, const BoneMap& map,
                   const RetargetOptions& options, const std::vector<int>& rot_track,
                   const std::vector<std::vector<V3>>& src_hand_path, RetargetResult& result) {
  const Skeleton& ts = target.skeleton;
  const size_t frames = result.times.size();
  struct Limb {
    int effector = -1;
    std::vector<int> joints;     // the three that move
    std::vector<double> weight;  // per frame, 0 = no IK
    std::vector<V3> goal;        // per frame (feet: filled once the poses are known)
    bool foot = false;
    const FootContacts* contact = nullptr;
  };
  std::vector<Limb> limbs;
  if (options.ik_feet) {
    result.contacts = detect_foot_contacts(source, clip, map, result.times);
    for (const FootContacts& c : result.contacts) {
      const std::string side = c.bone.substr(0, c.bone.size() - 4);
      const int a = bone_pair(map, side + "UpperLeg").second, b = bone_pair(map, side + "LowerLeg").second;
      if (a < 0 || b < 0 || c.target < 0) continue;
      Limb l;
      l.effector = c.target;
      l.joints = {a, b, c.target};
      l.foot = true;
      l.contact = &c;
      l.weight.assign(frames, 0);
      // Full weight in contact, easing linearly to 0 over `ik_ease` frames either side.
      const int ease = std::max(0, options.ik_ease);
      for (size_t f = 0; f < frames; ++f)
        if (c.contact[f])
          for (int d = -ease; d <= ease; ++d) {
            const long g = static_cast<long>(f) + d;
            if (g < 0 || g >= static_cast<long>(frames)) continue;
            const double w = 1.0 - static_cast<double>(std::abs(d)) / (ease + 1);
            l.weight[g] = std::max(l.weight[g], w);
          }
      limbs.push_back(std::move(l));
    }
  }
  if (options.ik_hands)
    for (int h = 0; h < 2; ++h) {
      const std::string side = h == 0 ? "left" : "right";
      const int a = bone_pair(map, side + "UpperArm").second, b = bone_pair(map, side + "LowerArm").second,
                c = bone_pair(map, side + "Hand").second;
      if (a < 0 || b < 0 || c < 0 || src_hand_path[h].size() != frames) continue;
      Limb l;
      l.effector = c;
      l.joints = {a, b, c};
      l.weight.assign(frames, 1);
      l.goal = src_hand_path[h];
      limbs.push_back(std::move(l));
    }
  if (limbs.empty()) return;

  std::vector<Transform> locals(ts.rest);
  WorldPose pose;
  // The feet's goals: where the retargeted ankle is, moved so that the joint the foot stands
  // on (ankle, or toe with the heel off) stays at its mean horizontal position over each
  // contact; easing frames take the nearest contact's spot in part. Heights are left as
  // retargeted.
  for (Limb& l : limbs) {
    if (!l.foot) continue;
    const FootContacts& fc = *l.contact;
    const int toe = fc.toe_target >= 0 ? fc.toe_target : fc.target;
    std::vector<V3> ankle(frames, V3::Zero()), toe_now(frames, V3::Zero());
    for (size_t f = 0; f < frames; ++f) {
      if (l.weight[f] <= 0) continue;
      pose_at(ts, result.clip, f, locals);
      pose.compute(ts, locals);
      ankle[f] = pose.pos[l.effector];
      toe_now[f] = pose.pos[toe];
    }
    l.goal = ankle;
    std::vector<size_t> claimed(frames, std::numeric_limits<size_t>::max());  // distance to the run that set it
    const std::vector<unsigned char>& c = fc.contact;
    const size_t ease = static_cast<size_t>(std::max(0, options.ik_ease));
    for (size_t f = 0; f < frames;) {
      if (!c[f]) {
        ++f;
        continue;
      }
      size_t e = f;
      while (e < frames && c[e] == c[f]) ++e;
      const std::vector<V3>& anchor = c[f] == 1 ? ankle : toe_now;
      V3 pin = V3::Zero();
      for (size_t g = f; g < e; ++g) pin += anchor[g];
      pin /= static_cast<double>(e - f);
      for (size_t g = f >= ease ? f - ease : 0; g < std::min(frames, e + ease); ++g) {
        const bool inside = g >= f && g < e;
        if (!inside && c[g]) continue;  // another contact's frame
        const size_t dist = inside ? 0 : (g < f ? f - g : g + 1 - e);
        if (dist >= claimed[g]) continue;
        claimed[g] = dist;
        const double w = inside ? 1.0 : l.weight[g];
        l.goal[g].x() = ankle[g].x() + w * (pin.x() - anchor[g].x());
        l.goal[g].z() = ankle[g].z() + w * (pin.z() - anchor[g].z());
      }
      f = e;
    }
  }
  std::vector<unsigned char> moving(ts.size(), 0);
  for (const Limb& l : limbs)
    for (int j : l.joints) moving[j] = 1;
  ik::PoseSkeletonOptions po;
  for (int j = 0; j < ts.size(); ++j)
    if (!moving[j]) po.locked.push_back(j);
  std::vector<ik::JointTarget> targets;
  std::vector<const Limb*> active;
  for (size_t f = 0; f < frames; ++f) {
    targets.clear();
    active.clear();
    pose_at(ts, result.clip, f, locals);
    pose.compute(ts, locals);
    for (const Limb& l : limbs) {
      if (l.weight[f] <= 0) continue;
      const V3 now = pose.pos[l.effector];
      const V3 goal = l.foot ? l.goal[f] : now + l.weight[f] * (l.goal[f] - now);
      targets.push_back({l.effector, goal, pose.rot[l.effector]});
      active.push_back(&l);
    }
    if (targets.empty()) continue;
    const ik::PoseSkeletonResult r = ik::pose_skeleton(ts, locals, targets, po);
    ++result.ik_frames;
    if (r.result.status != ik::Status::Converged) ++result.ik_unreached;
    for (const Limb* l : active)
      for (int j : l->joints) {
        if (rot_track[j] < 0) continue;
        Quat q = r.pose[j].rotation.normalized();
        if (!std::isfinite(q.w()) || !std::isfinite(q.x()) || !std::isfinite(q.y()) || !std::isfinite(q.z())) continue;
        float* v = &result.clip.tracks[rot_track[j]].values[f * 4];
        v[0] = q.x(), v[1] = q.y(), v[2] = q.z(), v[3] = q.w();
      }
  }
  // Keep each rotation track on one hemisphere from key to key.
  for (Track& tr : result.clip.tracks) {
    if (tr.path != TrackPath::Rotation) continue;
    for (size_t f = 1; f < frames; ++f) {
      float* a = &tr.values[(f - 1) * 4];
      float* b = &tr.values[f * 4];
      if (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] < 0)
        for (int c = 0; c < 4; ++c) b[c] = -b[c];
    }
  }
}

}  // namespace animkit::retarget
