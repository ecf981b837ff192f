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
// then the marker's offset (3).
struct MarkerResidual {
  struct Link {
    Eigen::Vector3d t;     // placement translation in the parent's frame
    Eigen::Quaterniond r;  // placement rotation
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
    for (size_t k = 0; k < n; ++k) {
      const Link& l = chain[k];
      V3 t = l.t.cast<T>();
      const Q placement = l.r.cast<T>();
      if (k == 0) t += placement * Eigen::Map<const V3>(p[0]);  // free root: translation in its placement frame
      pos += rot * t;
      const Q motion(p[1 + k][3], p[1 + k][0], p[1 + k][1], p[1 + k][2]);
      rot = rot * placement * motion;
    }
    const V3 world = pos + rot * Eigen::Map<const V3>(p[1 + n]);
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
inline std::vector<MarkerResidual::Link> chain_links(const ik::Model& model, const std::vector<int>& chain) {
  std::vector<MarkerResidual::Link> links;
  for (int a : chain) links.push_back({model.joints[a].origin_translation, model.joints[a].origin_rotation});
  return links;
}

// Adds marker `observed`'s residual at one frame to `problem`: the frame's root translation,
// the quaternions of `chain` (from root_chains), then the marker's offset block, weighted and
// robust (Cauchy of scale `robust_scale`: a mislabelled marker cannot drag the fit). Returns the
// residual's functor and its blocks, for evaluating it before or after the solve.
inline const MarkerResidual* add_marker_residual(ceres::Problem& problem, const ik::Model& model, const std::vector<int>& chain,
                                                 const Eigen::Vector3d& observed, PoseBlocks& pose, double* offset, double weight,
                                                 double robust_scale, std::vector<double*>* blocks_out = nullptr) {
  auto* f = new MarkerResidual;
  f->chain = chain_links(model, chain);
  f->observed = observed;
  auto* cost = new ceres::DynamicAutoDiffCostFunction<MarkerResidual, 4>(f);
  std::vector<double*> blocks{pose.root_t.data()};
  cost->AddParameterBlock(3);
  for (int a : chain) {
    cost->AddParameterBlock(4);
    blocks.push_back(pose.quats[a].data());
  }
  cost->AddParameterBlock(3);
  blocks.push_back(offset);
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
