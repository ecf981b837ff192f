#pragma once
// Ceres building blocks shared by calibration and the batch smoother: a skeleton pose as
// parameter blocks (root translation, one unit quaternion per joint), the marker residual that
// runs FK along one joint's chain (templated for automatic differentiation), and the pull of a
// rotation towards rest. Internal to the mocap module.
#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <memory>
#include <vector>

#include "animkit/ik/model.h"
#include "animkit/ik/skeleton_ik.h"
#include "animkit/mocap/joint_freedom.h"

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

// MarkerResidual with analytic Jacobians (the same parameter blocks), for the solves: one
// forward pass of FK along the chain, then each block's derivative from the frames it left.
// Automatic differentiation spent a quarter of the batch solve on this residual. The ambient
// Jacobian of a quaternion block is that of Eigen's q·v·q⁻¹ formula,
// v' = v + 2w (u × v) + 2 u × (u × v), as automatic differentiation sees it; Ceres' quaternion
// manifold maps it to the tangent space.
class MarkerCost final : public ceres::CostFunction {
 public:
  explicit MarkerCost(MarkerResidual f) : f_(std::move(f)) {
    const size_t n = f_.chain.size();
    int scales = 0;
    for (const auto& l : f_.chain) scales = std::max(scales, l.scale + 1);
    mutable_parameter_block_sizes()->push_back(3);
    for (size_t k = 0; k < n; ++k) mutable_parameter_block_sizes()->push_back(4);
    mutable_parameter_block_sizes()->push_back(3);
    for (int k = 0; k < scales; ++k) mutable_parameter_block_sizes()->push_back(1);
    set_num_residuals(3);
    for (const auto& l : f_.chain) placement_.push_back(l.r.toRotationMatrix());  // constant: once, not per evaluation
  }
  const MarkerResidual& functor() const { return f_; }

  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    using V3 = Eigen::Vector3d;
    using M3 = Eigen::Matrix3d;
    const auto& chain = f_.chain;
    const size_t n = chain.size();
    // The frames the forward pass leaves, for the Jacobians: on the stack for any body's chain,
    // per thread for longer ones (no allocation in the solver's loop either way).
    constexpr size_t kStack = 48;
    M3 R_stack[kStack], A_stack[kStack], M_stack[kStack];
    V3 p_stack[kStack];
    thread_local std::vector<M3> R_heap, A_heap, M_heap;
    thread_local std::vector<V3> p_heap;
    if (n > kStack) R_heap.resize(n), A_heap.resize(n), M_heap.resize(n), p_heap.resize(n);
    M3* R_ = n > kStack ? R_heap.data() : R_stack;  // world rotation after joint k
    M3* A_ = n > kStack ? A_heap.data() : A_stack;  // world rotation before joint k's motion
    M3* M_ = n > kStack ? M_heap.data() : M_stack;  // joint k's motion
    V3* p_ = n > kStack ? p_heap.data() : p_stack;  // joint k's world position
    V3 pos = V3::Zero();
    M3 rot = M3::Identity();
    double scale = 1;
    for (size_t k = 0; k < n; ++k) {
      const auto& l = chain[k];
      V3 t = l.t * scale;
      if (k == 0) t += placement_[0] * V3(p[0][0], p[0][1], p[0][2]);
      pos += rot * t;
      A_[k] = rot * placement_[k];
      M_[k] = Eigen::Quaterniond(p[1 + k][3], p[1 + k][0], p[1 + k][1], p[1 + k][2]).toRotationMatrix();
      rot = A_[k] * M_[k];
      R_[k] = rot;
      p_[k] = pos;
      scale = l.scale >= 0 ? p[2 + n + l.scale][0] : 1.0;
    }
    const V3 offset(p[1 + n][0], p[1 + n][1], p[1 + n][2]);
    const V3 world = pos + rot * (offset * scale);
    Eigen::Map<V3>{residual} = world - f_.observed;
    if (!jacobians) return true;
    using J3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    using J4 = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;
    if (jacobians[0]) Eigen::Map<J3>{jacobians[0]} = placement_[0];
    for (size_t k = 0; k < n; ++k) {
      if (!jacobians[1 + k]) continue;
      // The point in joint k's moved frame before its motion: v with world = p_k + A_k M(q) v.
      const V3 v = M_[k].transpose() * (A_[k].transpose() * (world - p_[k]));
      const V3 u(p[1 + k][0], p[1 + k][1], p[1 + k][2]);
      const double w = p[1 + k][3];
      M3 du = -2 * w * skew(v) + 2 * (u.dot(v) * M3::Identity() + u * v.transpose() - 2 * v * u.transpose());
      J4 j;
      j.leftCols<3>() = A_[k] * du;
      j.col(3) = A_[k] * (2 * u.cross(v));
      Eigen::Map<J4>{jacobians[1 + k]} = j;
    }
    if (jacobians[1 + n]) Eigen::Map<J3>{jacobians[1 + n]} = rot * scale;
    // A scale block multiplies the next link's translation (in the frame of the joint that
    // carries it) and, on the chain's last joint, the offset; shared blocks sum.
    for (size_t b = 2 + n; b < static_cast<size_t>(parameter_block_sizes().size()); ++b)
      if (jacobians[b]) Eigen::Map<V3>{jacobians[b]}.setZero();
    for (size_t k = 0; k < n; ++k) {
      const int sb = chain[k].scale;
      if (sb < 0 || !jacobians[2 + n + sb]) continue;
      Eigen::Map<V3> js(jacobians[2 + n + sb]);
      if (k + 1 < n)
        js += R_[k] * chain[k + 1].t;
      else
        js += rot * offset;
    }
    return true;
  }

 private:
  static Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
  }
  MarkerResidual f_;
  std::vector<Eigen::Matrix3d> placement_;  // each link's placement rotation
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

// One frame's pose as Ceres parameter blocks, for a model of one Free root and Ball, Hinge and
// Fixed joints (the tracker's model of a skeleton): a unit quaternion per joint. A fixed joint's
// stays the identity (hold_joint_freedoms keeps it constant), a hinge's is held about its axis
// by a stiff prior and projected onto it on the way back.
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
      if (jt.type == ik::JointType::Fixed) {
        quats[j] = {0, 0, 0, 1};
      } else if (jt.type == ik::JointType::Hinge) {
        const Eigen::Quaterniond h(Eigen::AngleAxisd(q[jt.iq], jt.axis));
        quats[j] = {h.x(), h.y(), h.z(), h.w()};
      } else {
        for (int c = 0; c < 4; ++c) quats[j][c] = q[jt.iq + (free ? 3 : 0) + c];
      }
    }
  }
  void to_q(const ik::Model& model, Eigen::VectorXd& q) const {
    for (int j = 0; j < model.size(); ++j) {
      const ik::Joint& jt = model.joints[j];
      if (jt.type == ik::JointType::Fixed) continue;
      const Eigen::Vector4d v = Eigen::Vector4d(quats[j][0], quats[j][1], quats[j][2], quats[j][3]).normalized();
      if (jt.type == ik::JointType::Hinge) {  // the turn about the axis (the twist of the swing–twist split)
        q[jt.iq] = 2 * std::atan2(v.head<3>().dot(jt.axis), v[3]);
        continue;
      }
      const bool free = jt.type == ik::JointType::Free;
      if (free)
        for (int c = 0; c < 3; ++c) q[jt.iq + c] = root_t[c];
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
inline std::vector<double*> chain_scales(const std::vector<int>& chain, const std::vector<double*>& scales,
                                         std::vector<int>* slot = nullptr) {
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

// A cost seen through a constant 3 × 3 matrix: r' = W r, J' = W J. A functional joint centre
// is a pseudo-observation measured in some directions only (a hinge's centre not along its axis).
class MetricCost final : public ceres::CostFunction {
 public:
  MetricCost(ceres::CostFunction* inner, const Eigen::Matrix3d& W) : inner_(inner), W_(W) {
    *mutable_parameter_block_sizes() = inner->parameter_block_sizes();
    set_num_residuals(3);
  }
  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    double r[3];
    if (!inner_->Evaluate(p, r, jacobians)) return false;
    Eigen::Map<Eigen::Vector3d>{residual} = W_ * Eigen::Map<const Eigen::Vector3d>(r);
    if (!jacobians) return true;
    const auto& sizes = parameter_block_sizes();
    for (size_t b = 0; b < sizes.size(); ++b) {
      if (!jacobians[b]) continue;
      using J = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
      Eigen::Map<J> j(jacobians[b], 3, sizes[b]);
      j = (W_ * j).eval();
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  Eigen::Matrix3d W_;
};

// Adds marker `observed`'s residual at one frame to `problem`: the frame's root translation,
// the quaternions of `chain` (from root_chains), the marker's offset block, then the length
// scales of the chain's segments that have one in `scales` (see chain_links); weighted and robust
// (Cauchy of scale `robust_scale`: a mislabelled marker cannot drag the fit). Returns the
// residual's functor and its blocks, for evaluating it before or after the solve.
inline const MarkerResidual* add_marker_residual(ceres::Problem& problem, const ik::Model& model,
                                                 const std::vector<int>& chain, const Eigen::Vector3d& observed,
                                                 PoseBlocks& pose, double* offset, double weight, double robust_scale,
                                                 std::vector<double*>* blocks_out = nullptr,
                                                 const std::vector<double*>& scales = {},
                                                 const Eigen::Matrix3d* metric = nullptr) {
  MarkerResidual f;
  f.chain = chain_links(model, chain, scales);
  f.observed = observed;
  auto* cost = new MarkerCost(std::move(f));
  std::vector<double*> blocks = marker_blocks(chain, pose, offset, scales);
  problem.AddResidualBlock(metric ? static_cast<ceres::CostFunction*>(new MetricCost(cost, *metric)) : cost,
                           new ceres::ScaledLoss(new ceres::CauchyLoss(robust_scale), weight, ceres::TAKE_OWNERSHIP),
                           blocks);
  if (blocks_out) *blocks_out = std::move(blocks);
  return &cost->functor();
}

// Whether the model is what PoseBlocks holds: a Free root, Ball, Hinge and Fixed joints.
inline bool pose_blocks_hold(const ik::Model& model) {
  for (const ik::Joint& j : model.joints)
    if (j.type == ik::JointType::Slide) return false;
  return true;
}

// The skeleton's joints as the tracker solves them: the root free, every other joint a ball,
// or what `joints` says (per skeleton joint; empty: all balls).
inline ik::Model tracker_model(const Skeleton& skeleton, const std::vector<JointFreedom>& joints) {
  ik::SkeletonModelOptions mo;
  mo.root_translates = true;
  ik::Model model = ik::model_from_skeleton(skeleton, {}, mo);
  bool changed = false;
  for (int j = 0; j < model.size() && j < static_cast<int>(joints.size()); ++j) {
    ik::Joint& jt = model.joints[j];
    if (jt.type != ik::JointType::Ball || joints[j].kind == JointFreedom::Kind::Ball) continue;
    changed = true;
    if (joints[j].kind == JointFreedom::Kind::Fixed) {
      jt.type = ik::JointType::Fixed;
    } else {
      jt.type = ik::JointType::Hinge;
      jt.axis = joints[j].axis.normalized();
    }
  }
  if (changed) model.finalize();
  return model;
}

// A hinge's quaternion held about its axis: √λ × its vector part across the axis.
struct HingePrior {
  Eigen::Vector3d axis;
  double weight;
  template <class T>
  bool operator()(const T* q, T* r) const {
    const T along = q[0] * T(axis[0]) + q[1] * T(axis[1]) + q[2] * T(axis[2]);
    for (int c = 0; c < 3; ++c) r[c] = T(weight) * (q[c] - along * T(axis[c]));
    return true;
  }
};

// What the model says of each joint's quaternion blocks in `pose`: a fixed joint's stays the
// identity, a hinge's turns about its axis (a stiff prior: a degree off it costs as a marker
// some centimetres off). Returns whether joint j's quaternion is free to move.
inline void hold_joint_freedoms(ceres::Problem& problem, const ik::Model& model, std::vector<PoseBlocks>& pose,
                                double hinge_weight = 100) {
  for (int j = 0; j < model.size(); ++j) {
    const ik::Joint& jt = model.joints[j];
    for (PoseBlocks& p : pose) {
      double* q = p.quats[j].data();
      if (!problem.HasParameterBlock(q)) continue;
      if (jt.type == ik::JointType::Fixed)
        problem.SetParameterBlockConstant(q);
      else if (jt.type == ik::JointType::Hinge)
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<HingePrior, 3, 4>(new HingePrior{jt.axis, hinge_weight}), nullptr, q);
    }
  }
}

}  // namespace animkit::mocap::detail
