#include "animkit/mocap/synthetic.h"

#include <cmath>
#include <random>

namespace animkit::mocap {

MarkerSet make_bone_marker_set(const Skeleton& sk, double min_fraction, double radius_fraction) {
  // Bone of joint j: from j to its first child (in the rest pose, in j's frame).
  std::vector<int> child(sk.size(), -1);
  for (int j = sk.size() - 1; j >= 0; --j)
    if (sk.parents[j] >= 0) child[sk.parents[j]] = j;
  double longest = 0;
  for (int j = 0; j < sk.size(); ++j)
    if (child[j] >= 0) longest = std::max(longest, static_cast<double>(sk.rest[child[j]].translation.norm()));
  MarkerSet set;
  for (int j = 0; j < sk.size(); ++j) {
    if (child[j] < 0) continue;
    const Eigen::Vector3d bone = sk.rest[child[j]].translation.cast<double>();
    const double L = bone.norm();
    if (L < min_fraction * longest) continue;
    const Eigen::Vector3d d = bone / L;
    const Eigen::Vector3d a =
        (std::abs(d.x()) < 0.9 ? d.cross(Eigen::Vector3d::UnitX()) : d.cross(Eigen::Vector3d::UnitY())).normalized();
    const Eigen::Vector3d b = d.cross(a);
    for (int k = 0; k < 3; ++k) {
      const double ang = 2 * M_PI * k / 3;
      MarkerSpec m;
      m.name = sk.names[j] + "_m" + std::to_string(k);
      m.joint_name = sk.names[j];
      m.joint = j;
      m.offset = (0.25 + 0.25 * k) * bone + radius_fraction * longest * (std::cos(ang) * a + std::sin(ang) * b);
      set.markers.push_back(m);
    }
  }
  return set;
}

namespace {
// Buffers for posing a skeleton frame after frame without allocating.
struct Poser {
  SamplingCursor cursor;
  std::vector<Transform> locals;
  std::vector<std::vector<float>> weights;
  std::vector<Mat4> lm, world;
};
}  // namespace

static void world_of(const Skeleton& sk, const Clip& clip, float t, Poser& ps) {
  ps.locals.assign(sk.rest.begin(), sk.rest.end());
  sample_clip(clip, t, Extrapolation::Clamp, ps.cursor, ps.locals, ps.weights);
  std::vector<Mat4>& lm = ps.lm;
  std::vector<Mat4>& world = ps.world;
  lm.resize(sk.size());
  world.resize(sk.size());
  local_matrices(ps.locals, lm);
  local_to_model(sk.parents, lm, world);
}

MarkerTrajectories synthesize_markers(const Skeleton& sk, const Clip& clip, const MarkerSet& set, double rate,
                                      const SyntheticOptions& o, Eigen::MatrixXd* truth) {
  const int nf = static_cast<int>(std::floor(clip.duration() * rate + 1e-6)) + 1;
  const int nm = static_cast<int>(set.markers.size());
  MarkerTrajectories m;
  for (const MarkerSpec& s : set.markers) m.names.push_back(s.name);
  m.rate = rate;
  m.source_units = "skeleton";
  m.up_axis = 'y';
  m.positions.resize(nf, 3 * nm);
  m.valid.setConstant(nf, nm, true);
  if (truth) *truth = joint_positions_of(sk, clip, nf, rate);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0, 1);
  std::uniform_real_distribution<double> uni(0, 1);
  Poser ps;
  ps.cursor.reset(clip);
  for (int f = 0; f < nf; ++f) {
    world_of(sk, clip, static_cast<float>(clip.start_time() + f / rate), ps);
    const std::vector<Mat4>& world = ps.world;
    for (int i = 0; i < nm; ++i) {
      const MarkerSpec& s = set.markers[i];
      const Eigen::Matrix4d W = world[s.joint].cast<double>();
      Eigen::Vector3d p = W.block<3, 3>(0, 0) * *s.offset + W.block<3, 1>(0, 3);
      if (o.noise_sigma > 0) p += o.noise_sigma * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      const bool drop = (o.dropout > 0 && uni(rng) < o.dropout) ||
                        (i == o.gap_marker && f >= o.gap_start && f < o.gap_start + o.gap_frames);
      m.valid(f, i) = !drop;
      m.positions.block<1, 3>(f, 3 * i) =
          drop ? Eigen::RowVector3d::Constant(std::nan("")) : Eigen::RowVector3d(p.transpose());
    }
  }
  return m;
}

Eigen::MatrixXd joint_positions_of(const Skeleton& sk, const Clip& clip, int frames, double rate) {
  Eigen::MatrixXd out(frames, 3 * sk.size());
  Poser ps;
  ps.cursor.reset(clip);
  for (int f = 0; f < frames; ++f) {
    world_of(sk, clip, static_cast<float>(clip.start_time() + f / rate), ps);
    for (int j = 0; j < sk.size(); ++j)
      out.block<1, 3>(f, 3 * j) = ps.world[j].block<3, 1>(0, 3).cast<double>().transpose();
  }
  return out;
}

}  // namespace animkit::mocap
