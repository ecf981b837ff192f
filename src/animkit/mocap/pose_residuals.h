#pragma once
// Ceres building blocks shared by calibration and the batch smoother: a skeleton pose as
// parameter blocks (root translation, one unit quaternion per joint), the marker residual that
// runs FK along one joint's chain (templated for automatic differentiation), and the pull of a
// rotation towards rest. Internal to the mocap module.
#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <vector>

#include "animkit/ik/model.h"

namespace animkit::mocap::detail {

// Residual of one marker at one frame: FK along the joint's chain (root first). Parameter
// blocks: root translation (3), then one unit quaternion (x, y, z, w) per joint of the chain,
// then the marker's offset (3), then the length scales (1 each) of the chain's segments, each
// distinct block once, in chain order (calibration with per-segment scales: a segment's scale
// multiplies everything placed in its frame, the next joint's translation and, on the last
// segment, the offset; segments may share a block).
struct MarkerResidual {
  struct Link {
    Eigen::Vector3d t;     // placement translation in the parent's frame
    Eigen::Quaterniond r;  // placement rotation
    int scale = -1;        // this joint's segment's scale: index among the scale blocks (-1: none)
  };
  std::vector<Link> chain;  // root … marker's joint
  Eigen::Vector3d observed;

  template <class T>
  bool operator()(T const* const* p, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using Q = Eigen::Quaternion<T>;
    const size_t n = chain.size();
    V3 pos = V3::Zero();
    Q rot = Q::Identity();
    T scale(1);  // of the segment the current link hangs in
    for (size_t k = 0; k < n; ++k) {
      const Link& l = chain[k];
      V3 t = l.t.cast<T>() * scale;
      const Q placement = l.r.cast<T>();
      if (k == 0) t += placement * Eigen::Map<const V3>(p[0]);  // free root: translation in its placement frame
      pos += rot * t;
      const Q motion(p[1 + k][3], p[1 + k][0], p[1 + k][1], p[1 + k][2]);
      rot = rot * placement * motion;
      scale = l.scale >= 0 ? p[2 + n + l.scale][0] : T(1);
    }
    const V3 world = pos + rot * (Eigen::Map<const V3>(p[1 + n]) * scale);
    for (int c = 0; c < 3; ++c) residual[c] = world[c] - T(observed[c]);
    return true;
  }
};

// A weak pull of a joint rotation towards the rest pose. The data cannot see a segment's twist
// about its own bone when the twist is matched by rotating the segment's marker offsets the
// other way (the joints below lie on the bone axis and do not move): a gauge freedom that leaves
// LM wandering. This prior fixes it at the twist nearest the rest pose, at no cost to the fit.
struct RotationPrior {
  double weight;
  template <class T>
  bool operator()(const T* q, T* r) const {
    // Vector part of the shortest-arc quaternion: sin(θ/2)·axis.
    const T s = q[3] < T(0) ? T(-1) : T(1);
    for (int c = 0; c < 3; ++c) r[c] = T(weight) * s * q[c];
    return true;
  }
};

// One frame's pose as Ceres parameter blocks, for a model of one Free root and Ball joints (the
// tracker's model of a skeleton).
struct PoseBlocks {
  std::array<double, 3> root_t{};
  std::vector<std::array<double, 4>> quats;  // x, y, z, w per joint

  void from_q(const ik::Model& model, const Eigen::VectorXd& q) {
    quats.resize(model.size());
    for (int j = 0; j < model.size(); ++j) {
      const ik::Joint& jt = model.joints[j];
      const bool free = jt.type == ik::JointType::Free;
      if (free)
        for (int c = 0; c < 3; ++c) root_t[c] = q[jt.iq + c];
      for (int c = 0; c < 4; ++c) quats[j][c] = q[jt.iq + (free ? 3 : 0) + c];
    }
  }
  void to_q(const ik::Model& model, Eigen::VectorXd& q) const {
    for (int j = 0; j < model.size(); ++j) {
      const ik::Joint& jt = model.joints[j];
      const bool free = jt.type == ik::JointType::Free;
      if (free)
        for (int c = 0; c < 3; ++c) q[jt.iq + c] = root_t[c];
      const Eigen::Vector4d v = Eigen::Vector4d(quats[j][0], quats[j][1], quats[j][2], quats[j][3]).normalized();
      for (int c = 0; c < 4; ++c) q[jt.iq + (free ? 3 : 0) + c] = v[c];
    }
  }
};

// Every joint's chain from its root, root first.
inline std::vector<std::vector<int>> root_chains(const ik::Model& model) {
  std::vector<std::vector<int>> chains(model.size());
  for (int j = 0; j < model.size(); ++j) {
    for (int a = j; a >= 0; a = model.joints[a].parent) chains[j].push_back(a);
    std::reverse(chains[j].begin(), chains[j].end());
  }
  return chains;
}

// The links of a chain, for MarkerResidual.
// The distinct scale blocks along a chain, in chain order, and each chain joint's index among
// them (-1: none). `scales`: empty, or one pointer per model joint (null where its segment has
// no scale; segments may share one).
inline std::vector<double*> chain_scales(const std::vector<int>& chain, const std::vector<double*>& scales, std::vector<int>* slot = nullptr) {
  std::vector<double*> unique;
  if (slot) slot->assign(chain.size(), -1);
  if (scales.empty()) return unique;
  for (size_t k = 0; k < chain.size(); ++k) {
    double* b = scales[chain[k]];
    if (!b) continue;
    auto it = std::find(unique.begin(), unique.end(), b);
    if (slot) (*slot)[k] = static_cast<int>(it - unique.begin());
    if (it == unique.end()) unique.push_back(b);
  }
  return unique;
}

inline std::vector<MarkerResidual::Link> chain_links(const ik::Model& model, const std::vector<int>& chain,
                                                     const std::vector<double*>& scales = {}) {
  std::vector<int> slot;
  chain_scales(chain, scales, &slot);
  std::vector<MarkerResidual::Link> links;
  for (size_t k = 0; k < chain.size(); ++k)
    links.push_back({model.joints[chain[k]].origin_translation, model.joints[chain[k]].origin_rotation, slot[k]});
  return links;
}

// The parameter blocks of a marker residual, in MarkerResidual's order.
inline std::vector<double*> marker_blocks(const std::vector<int>& chain, PoseBlocks& pose, double* offset,
                                          const std::vector<double*>& scales = {}) {
  std::vector<double*> blocks{pose.root_t.data()};
  for (int a : chain) blocks.push_back(pose.quats[a].data());
  blocks.push_back(offset);
  for (double* b : chain_scales(chain, scales)) blocks.push_back(b);
  return blocks;
}

// Adds marker `observed`'s residual at one frame to `problem`: the frame's root translation,
// the quaternions of `chain` (from root_chains), the marker's offset block, then the length
// scales of the chain's segments that have one in `scales` (see chain_links); weighted and robust
// (Cauchy of scale `robust_scale`: a mislabelled marker cannot drag the fit). Returns the
// residual's functor and its blocks, for evaluating it before or after the solve.
inline const MarkerResidual* add_marker_residual(ceres::Problem& problem, const ik::Model& model, const std::vector<int>& chain,
                                                 const Eigen::Vector3d& observed, PoseBlocks& pose, double* offset, double weight,
                                                 double robust_scale, std::vector<double*>* blocks_out = nullptr,
                                                 const std::vector<double*>& scales = {}) {
  auto* f = new MarkerResidual;
  f->chain = chain_links(model, chain, scales);
  f->observed = observed;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<MarkerResidual, 4>(f);
  std::vector<double*> blocks = marker_blocks(chain, pose, offset, scales);
  cost->AddParameterBlock(3);
  for (size_t k = 0; k < chain.size(); ++k) cost->AddParameterBlock(4);
  cost->AddParameterBlock(3);
  for (size_t k = 2 + chain.size(); k < blocks.size(); ++k) cost->AddParameterBlock(1);
  cost->SetNumResiduals(3);
  problem.AddResidualBlock(cost, new ceres::ScaledLoss(new ceres::CauchyLoss(robust_scale), weight, ceres::TAKE_OWNERSHIP), blocks);
  if (blocks_out) *blocks_out = std::move(blocks);
  return f;
}

// Whether the model is what PoseBlocks holds: Free roots and Ball joints only.
inline bool free_and_ball_only(const ik::Model& model) {
  for (const ik::Joint& j : model.joints)
    if (j.type != ik::JointType::Free && j.type != ik::JointType::Ball) return false;
  return true;
}

}  // namespace animkit::mocap::detail
