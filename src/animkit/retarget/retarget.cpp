#include "animkit/retarget/retarget.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "animkit/core/error.h"
#include "animkit/skeleton/skeleton.h"
#include "world_pose.h"

namespace animkit::retarget {

using detail::bone_pair;
using detail::Qd;
using detail::V3;
using detail::WorldPose;

namespace {
double rest_size(const std::vector<V3>& pos) {
  if (pos.empty()) return 1;
  Eigen::AlignedBox3d box;
  for (const V3& p : pos) box.extend(p);
  const double d = box.diagonal().norm();
  return d > 0 && std::isfinite(d) ? d : 1;
}

// The rotation that best turns each `from[i]` onto `to[i]` (unit vectors): the smallest
// rotation for one pair, Wahba's problem (SVD) for more, identity for none.
Qd align(const std::vector<V3>& from, const std::vector<V3>& to) {
  if (from.empty()) return Qd::Identity();
  if (from.size() == 1) return Qd::FromTwoVectors(from[0], to[0]);
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) b += to[i] * from[i].transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  return Qd(r).normalized();
}

// The frames of a clip: every track's key times, merged.
std::vector<float> frame_times(const Clip& clip) {
  std::vector<float> t;
  for (const Track& tr : clip.tracks)
    if (tr.path != TrackPath::Weights) t.insert(t.end(), tr.times.begin(), tr.times.end());
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

std::vector<int> pair_of_target(const BoneMap& map, int n) {
  std::vector<int> of(n, -1);
  for (size_t i = 0; i < map.pairs.size(); ++i) of[map.pairs[i].target] = static_cast<int>(i);
  return of;
}

}  // namespace

std::vector<std::vector<int>> mapped_children(const BoneMap& map, const Skeleton& target) {
  const std::vector<int> of = pair_of_target(map, target.size());
  std::vector<int> ancestor(target.size(), -1);  // nearest mapped proper ancestor's pair
  for (int k = 0; k < target.size(); ++k) {
    const int p = target.parents[k];
    ancestor[k] = p < 0 ? -1 : (of[p] >= 0 ? of[p] : ancestor[p]);
  }
  std::vector<std::vector<int>> children(map.pairs.size());
  for (int k = 0; k < target.size(); ++k)
    if (of[k] >= 0 && ancestor[k] >= 0) children[ancestor[k]].push_back(of[k]);
  return children;
}

RetargetResult retarget_clip(const Scene& source, const Clip& clip, const Scene& target, const BoneMap& map,
                             const RetargetOptions& options) {
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  if (map.pairs.empty()) throw InputError(source.source, "bone map", "the map pairs no joints");
  for (const BonePair& p : map.pairs)
    if (p.source < 0 || p.source >= ss.size() || p.target < 0 || p.target >= ts.size())
      throw InputError(source.source, "bone map", "a pair names a joint outside the skeletons");
  RetargetResult result;
  result.times = frame_times(clip);
  if (result.times.empty())
    throw InputError(source.source, "clip \"" + clip.name + "\"", "has no keys: there is no motion to retarget");

  WorldPose src_rest, tgt_rest;
  src_rest.compute(ss, ss.rest);
  tgt_rest.compute(ts, ts.rest);
  const double src_eps = 1e-6 * rest_size(src_rest.pos), tgt_eps = 1e-6 * rest_size(tgt_rest.pos);

  const size_t n_pairs = map.pairs.size();
  const std::vector<int> of = pair_of_target(map, ts.size());
  const std::vector<std::vector<int>> children = mapped_children(map, ts);
  // Each pair's usable children (a bone on both sides at rest) and the target bone in the
  // joint's own rest frame.
  std::vector<std::vector<int>> kids(n_pairs);
  std::vector<std::vector<V3>> local_bone(n_pairs);
  for (size_t i = 0; i < n_pairs; ++i) {
    const BonePair& p = map.pairs[i];
    for (int c : children[i]) {
      const BonePair& q = map.pairs[c];
      const V3 ds = src_rest.pos[q.source] - src_rest.pos[p.source];
      const V3 dt = tgt_rest.pos[q.target] - tgt_rest.pos[p.target];
      if (ds.norm() <= src_eps || dt.norm() <= tgt_eps) continue;
      kids[i].push_back(c);
      local_bone[i].push_back((tgt_rest.rot[p.target].conjugate() * dt).normalized());
    }
  }
  // The rest alignment, parents first: a pair inherits its mapped parent's and corrects it so
  // that its bones point as the source's do at rest.
  std::vector<int> parent_pair(n_pairs, -1);
  for (size_t i = 0; i < n_pairs; ++i)
    for (int c : children[i]) parent_pair[c] = static_cast<int>(i);
  std::vector<int> order(n_pairs);
  for (size_t i = 0; i < n_pairs; ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return map.pairs[a].target < map.pairs[b].target; });
  std::vector<Qd> alignment(n_pairs, Qd::Identity());
  std::vector<V3> from, to;
  for (int i : order) {
    const BonePair& p = map.pairs[i];
    const Qd inherited = parent_pair[i] >= 0 ? alignment[parent_pair[i]] : Qd::Identity();
    from.clear();
    to.clear();
    for (size_t c = 0; c < kids[i].size(); ++c) {
      from.push_back(inherited * tgt_rest.rot[p.target] * local_bone[i][c]);
      to.push_back((src_rest.pos[map.pairs[kids[i][c]].source] - src_rest.pos[p.source]).normalized());
    }
    alignment[i] = (align(from, to) * inherited).normalized();
  }

  // The root's path: scaled by the ratio of leg lengths.
  double scale = options.scale;
  if (!(scale > 0)) {
    double ls = 0, lt = 0;
    for (const char* side : {"left", "right"}) {
      const auto [s, t] = detail::leg_lengths(map, side, src_rest, tgt_rest);
      ls += s, lt += t;
    }
    if (!(ls > src_eps && lt > tgt_eps)) {  // no legs named: every mapped bone
      ls = lt = 0;
      for (size_t i = 0; i < n_pairs; ++i)
        for (int c : kids[i]) {
          ls += (src_rest.pos[map.pairs[c].source] - src_rest.pos[map.pairs[i].source]).norm();
          lt += (tgt_rest.pos[map.pairs[c].target] - tgt_rest.pos[map.pairs[i].target]).norm();
        }
    }
    scale = ls > 0 && lt > 0 ? lt / ls : 1;
  }
  result.scale = scale;
  for (size_t i = 0; i < n_pairs; ++i)
    if (parent_pair[i] < 0) result.roots.push_back(map.pairs[i].target);
  std::sort(result.roots.begin(), result.roots.end());

  // The tracks: a rotation per mapped target joint, a translation per root.
  Clip& out = result.clip;
  out.name = options.clip_name.empty() ? clip.name : options.clip_name;
  if (options.clip_name.empty()) {
    auto taken = [&](const std::string& n) {
      return std::any_of(target.clips.begin(), target.clips.end(), [&](const Clip& c) { return c.name == n; });
    };
    if (out.name.empty()) out.name = "retargeted";
    const std::string base = out.name;
    for (int k = 2; taken(out.name); ++k) out.name = base + " (retargeted" + (k > 2 ? " " + std::to_string(k - 1) : "") + ")";
  }
  out.sample_period = clip.sample_period;
  const size_t frames = result.times.size();
  std::vector<int> rot_track(ts.size(), -1), pos_track(ts.size(), -1);
  auto add_track = [&](int joint, TrackPath path, int width) {
    Track tr;
    tr.target = joint;
    tr.path = path;
    tr.width = width;
    tr.times = result.times;
    tr.values.reserve(frames * width);
    out.tracks.push_back(std::move(tr));
    return static_cast<int>(out.tracks.size()) - 1;
  };
  for (int k = 0; k < ts.size(); ++k) {
    if (of[k] < 0) continue;
    rot_track[k] = add_track(k, TrackPath::Rotation, 4);
    if (parent_pair[of[k]] < 0) pos_track[k] = add_track(k, TrackPath::Translation, 3);
  }

  std::vector<Transform> src_locals(ss.rest);
  std::vector<std::vector<float>> weights(ss.size());  // morph weights sampled, unused
  SamplingCursor cursor;
  WorldPose src;
  std::vector<Qd> tgt_rot(ts.size());
  std::vector<Eigen::Affine3d> tgt_world(ts.size());
  std::vector<Qd> previous(ts.size(), Qd::Identity());
  // With ik_hands: where each source hand is, scaled as the root's path.
  std::vector<std::vector<V3>> src_hand_path(2);
  const int src_hands[2] = {bone_pair(map, "leftHand").first, bone_pair(map, "rightHand").first};
  for (size_t f = 0; f < frames; ++f) {
    std::copy(ss.rest.begin(), ss.rest.end(), src_locals.begin());
    sample_clip(clip, result.times[f], Extrapolation::Clamp, cursor, src_locals, weights);
    src.compute(ss, src_locals);
    if (options.ik_hands)
      for (int h = 0; h < 2; ++h)
        if (src_hands[h] >= 0) src_hand_path[h].push_back(scale * src.pos[src_hands[h]]);
    for (int k = 0; k < ts.size(); ++k) {
      const int p = ts.parents[k];
      const Transform& rest = ts.rest[k];
      Qd local_rot = rest.rotation.cast<double>().normalized();
      V3 local_pos = rest.translation.cast<double>();
      if (of[k] >= 0) {
        const int i = of[k];
        const BonePair& bp = map.pairs[i];
        // The source joint's turn from its rest orientation, applied to the aligned target rest.
        const Qd turn = src.rot[bp.source] * src_rest.rot[bp.source].conjugate();
        Qd world = (turn * alignment[i] * tgt_rest.rot[k]).normalized();
        // Then the bones put exactly where the source's point this frame (the source's unmapped
        // joints between two mapped ones may have moved them).
        from.clear();
        to.clear();
        for (size_t c = 0; c < kids[i].size(); ++c) {
          const V3 d = src.pos[map.pairs[kids[i][c]].source] - src.pos[bp.source];
          if (!(d.norm() > src_eps)) continue;
          from.push_back(world * local_bone[i][c]);
          to.push_back(d.normalized());
        }
        world = (align(from, to) * world).normalized();
        local_rot = p < 0 ? world : (tgt_rot[p].conjugate() * world).normalized();
        if (pos_track[k] >= 0) {
          const V3 wanted = scale * src.pos[bp.source];
          local_pos = p < 0 ? wanted : V3(tgt_world[p].inverse() * wanted);
        }
      }
      tgt_rot[k] = p < 0 ? local_rot : (tgt_rot[p] * local_rot).normalized();
      Eigen::Affine3d m = Eigen::Affine3d::Identity();
      m.translate(local_pos).rotate(local_rot).scale(rest.scale.cast<double>());
      tgt_world[k] = p < 0 ? m : tgt_world[p] * m;
      if (rot_track[k] >= 0) {
        if (f > 0 && previous[k].dot(local_rot) < 0) local_rot.coeffs() = -local_rot.coeffs();
        previous[k] = local_rot;
        std::vector<float>& v = out.tracks[rot_track[k]].values;
        for (int c = 0; c < 4; ++c) v.push_back(static_cast<float>(local_rot.coeffs()[c]));
      }
      if (pos_track[k] >= 0) {
        std::vector<float>& v = out.tracks[pos_track[k]].values;
        for (int c = 0; c < 3; ++c) v.push_back(static_cast<float>(local_pos[c]));
      }
    }
  }
  if (options.ik_feet || options.ik_hands)
    detail::apply_limb_ik(source, clip, target, map, options, rot_track, src_hand_path, result);
  for (const Track& tr : out.tracks)
    for (float v : tr.values)
      if (!std::isfinite(v))
        throw InputError(source.source, "clip \"" + clip.name + "\"",
                         "retargeting gave a non-finite value (the source's motion holds one)");
  return result;
}

DirectionQuality bone_direction_quality(const Scene& source, const Clip& source_clip, const Scene& target,
                                        const Clip& target_clip, const BoneMap& map, const std::vector<float>& times) {
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = target.skeleton;
  const std::vector<std::vector<int>> children = mapped_children(map, ts);
  auto world_positions = [](const Skeleton& s, const std::vector<Transform>& locals, std::vector<Mat4>& lm,
                            std::vector<Mat4>& wm) {
    lm.resize(s.size());
    wm.resize(s.size());
    local_matrices(locals, lm);
    local_to_model(s.parents, lm, wm);
  };
  std::vector<Mat4> lm, src_w, tgt_w;
  world_positions(ss, ss.rest, lm, src_w);
  world_positions(ts, ts.rest, lm, tgt_w);
  auto size_of = [](const std::vector<Mat4>& w) {
    Eigen::AlignedBox3f box;
    for (const Mat4& m : w) box.extend(m.block<3, 1>(0, 3));
    return w.empty() ? 1.0 : std::max(1e-30, static_cast<double>(box.diagonal().norm()));
  };
  const double src_eps = 1e-6 * size_of(src_w), tgt_eps = 1e-6 * size_of(tgt_w);
  struct Bone {
    int s0, s1, t0, t1;
  };
  std::vector<Bone> bones;
  DirectionQuality q;
  for (size_t i = 0; i < map.pairs.size(); ++i)
    for (int c : children[i]) {
      const BonePair& a = map.pairs[i];
      const BonePair& b = map.pairs[c];
      const Eigen::Vector3f ds = src_w[b.source].block<3, 1>(0, 3) - src_w[a.source].block<3, 1>(0, 3);
      const Eigen::Vector3f dt = tgt_w[b.target].block<3, 1>(0, 3) - tgt_w[a.target].block<3, 1>(0, 3);
      if (ds.norm() <= src_eps || dt.norm() <= tgt_eps) continue;
      bones.push_back({a.source, b.source, a.target, b.target});
      q.bones.push_back({ss.names[a.source], ts.names[a.target], ss.names[b.source], ts.names[b.target], 0, 0});
    }
  std::vector<std::vector<double>> angles(bones.size());
  std::vector<Transform> sl(ss.rest), tl(ts.rest);
  std::vector<std::vector<float>> weights(std::max(ss.size(), ts.size()));  // morph weights sampled, unused
  SamplingCursor cs, ct;
  for (float t : times) {
    std::copy(ss.rest.begin(), ss.rest.end(), sl.begin());
    std::copy(ts.rest.begin(), ts.rest.end(), tl.begin());
    sample_clip_reference(source_clip, t, Extrapolation::Clamp, cs, sl, weights);
    sample_clip_reference(target_clip, t, Extrapolation::Clamp, ct, tl, weights);
    world_positions(ss, sl, lm, src_w);
    world_positions(ts, tl, lm, tgt_w);
    for (size_t b = 0; b < bones.size(); ++b) {
      const Eigen::Vector3d ds =
          (src_w[bones[b].s1].block<3, 1>(0, 3) - src_w[bones[b].s0].block<3, 1>(0, 3)).cast<double>();
      const Eigen::Vector3d dt =
          (tgt_w[bones[b].t1].block<3, 1>(0, 3) - tgt_w[bones[b].t0].block<3, 1>(0, 3)).cast<double>();
      if (ds.norm() <= src_eps || dt.norm() <= tgt_eps) continue;
      angles[b].push_back(std::atan2(ds.cross(dt).norm(), ds.dot(dt)) * 180 / M_PI);
    }
  }
  std::vector<double> all;
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  for (size_t b = 0; b < bones.size(); ++b) {
    q.bones[b].median_deg = median(angles[b]);
    for (double a : angles[b]) q.bones[b].max_deg = std::max(q.bones[b].max_deg, a);
    q.max_deg = std::max(q.max_deg, q.bones[b].max_deg);
    all.insert(all.end(), angles[b].begin(), angles[b].end());
  }
  q.median_deg = median(all);
  return q;
}

}  // namespace animkit::retarget
