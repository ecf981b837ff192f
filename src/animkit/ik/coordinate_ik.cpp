#include "animkit/ik/coordinate_ik.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "animkit/core/error.h"

namespace animkit::ik {
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& what) { throw InputError("coordinate IK", where, what); }

}  // namespace

CoordinateIk::CoordinateIk(const Skeleton& skeleton, const CoordinateModel& model, std::vector<CoordinateMarker> markers,
                           std::vector<CoordinateTask> tasks, CoordinateIkOptions options)
    : skeleton_(skeleton), model_(model), markers_(std::move(markers)), tasks_(std::move(tasks)), options_(options) {
  const int nj = skeleton_.size();
  if (static_cast<int>(model_.joints.size()) != nj) bad("model", "its joints do not match the skeleton's");
  const int nc = static_cast<int>(model_.coordinates.size());
  for (size_t k = 0; k < markers_.size(); ++k) {
    const CoordinateMarker& m = markers_[k];
    if (m.joint < 0 || m.joint >= nj) bad("markers[" + std::to_string(k) + "]", "is on no joint of the skeleton");
    if (!(m.weight >= 0) || !std::isfinite(m.weight) || !m.offset.allFinite())
      bad("markers[" + std::to_string(k) + "]", "weight or offset is negative or not finite");
  }
  for (size_t k = 0; k < tasks_.size(); ++k) {
    const CoordinateTask& t = tasks_[k];
    if (t.coordinate < 0 || t.coordinate >= nc) bad("tasks[" + std::to_string(k) + "]", "names no coordinate");
    if (!(t.weight >= 0) || !std::isfinite(t.weight) || !std::isfinite(t.target))
      bad("tasks[" + std::to_string(k) + "]", "weight or target is negative or not finite");
  }
  free_index_.assign(nc, -1);
  for (int c = 0; c < nc; ++c)
    if (model_.coordinates[c].free()) free_index_[c] = static_cast<int>(free_.size()), free_.push_back(c);
  // A marker moves with every joint on its path to the root.
  in_subtree_.assign(nj, std::vector<char>(markers_.size(), 0));
  for (size_t k = 0; k < markers_.size(); ++k)
    for (int j = markers_[k].joint; j >= 0; j = skeleton_.parents[j]) in_subtree_[j][k] = 1;
  world_.resize(nj);
  positions_.resize(3, static_cast<Eigen::Index>(markers_.size()));
}

void CoordinateIk::forward(const Eigen::VectorXd& q) {
  model_.local_transforms(q, local_);
  for (int j = 0; j < skeleton_.size(); ++j)
    world_[j] = skeleton_.parents[j] < 0 ? local_[j] : world_[skeleton_.parents[j]] * local_[j];
  for (size_t k = 0; k < markers_.size(); ++k)
    positions_.col(static_cast<Eigen::Index>(k)) = world_[markers_[k].joint] * markers_[k].offset;
}

void CoordinateIk::jacobian(const Eigen::VectorXd& q_in) {
  Eigen::VectorXd q = q_in;
  model_.complete(q);
  const int nc = static_cast<int>(model_.coordinates.size()), nf = static_cast<int>(free_.size());
  // ∂q_model/∂q_free: 1 for a free coordinate, 0 for a locked one, the coupling's slope times
  // its independent coordinate's row for a coupled one (in coupling order).
  sensitivity_.setZero(nc, nf);
  for (int k = 0; k < nf; ++k) sensitivity_(free_[k], k) = 1;
  for (int d : model_.coupling_order) {
    const Coordinate& c = model_.coordinates[d];
    sensitivity_.row(d) = c.coupling.derivative(q[c.independent]) * sensitivity_.row(c.independent);
  }
  const Eigen::Index nm = static_cast<Eigen::Index>(markers_.size());
  J_.setZero(3 * nm, nf);
  for (int j = 0; j < skeleton_.size(); ++j) {
    const CoordinateJoint& cj = model_.joints[j];
    if (cj.axes.empty()) continue;
    // The joint's frame F in the world, and the axes' translation t (in F).
    const Eigen::Isometry3d WB =
        (skeleton_.parents[j] < 0 ? Eigen::Isometry3d::Identity() : world_[skeleton_.parents[j]]) * cj.before;
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    for (const CoordinateAxis& a : cj.axes)
      if (!a.rotation) t += a.function.value(a.coordinate >= 0 ? q[a.coordinate] : 0.0) * a.axis;
    const Eigen::Vector3d origin = WB * t;
    Eigen::Matrix3d before_axis = Eigen::Matrix3d::Identity();  // the rotations before this axis
    for (const CoordinateAxis& a : cj.axes) {
      const double x = a.coordinate >= 0 ? q[a.coordinate] : 0.0;
      if (a.coordinate >= 0 && sensitivity_.row(a.coordinate).any()) {
        const double slope = a.function.derivative(x);
        // x = WB·(R y + t): a rotation by θ_k about (rotations before k)·a_k through the
        // origin of the translated frame; a translation along a_k.
        const Eigen::Vector3d dir = WB.linear() * (a.rotation ? Eigen::Vector3d(before_axis * a.axis) : a.axis);
        for (Eigen::Index k = 0; k < nm; ++k) {
          if (!in_subtree_[j][k]) continue;
          const Eigen::Vector3d d = slope * (a.rotation ? Eigen::Vector3d(dir.cross(positions_.col(k) - origin)) : dir);
          for (int f = 0; f < nf; ++f) {
            const double s = sensitivity_(a.coordinate, f);
            if (s != 0) J_.block<3, 1>(3 * k, f) += s * d;
          }
        }
      }
      if (a.rotation) before_axis = before_axis * Eigen::AngleAxisd(a.function.value(x), a.axis).toRotationMatrix();
    }
  }
}

Eigen::Matrix3Xd CoordinateIk::marker_positions(const Eigen::VectorXd& q) {
  forward(q);
  return positions_;
}

Eigen::MatrixXd CoordinateIk::marker_jacobian(const Eigen::VectorXd& q) {
  forward(q);
  jacobian(q);
  return J_;
}

void CoordinateIk::solve(const MarkerTrajectories& take, int frame, Eigen::VectorXd& q, CoordinateIkResult& result) {
  result = CoordinateIkResult();
  const int nf = static_cast<int>(free_.size());
  model_.complete(q);
  for (int k = 0; k < nf; ++k) {  // a start outside a clamped range is brought in
    const Coordinate& c = model_.coordinates[free_[k]];
    if (c.clamped) q[free_[k]] = std::clamp(q[free_[k]], c.min, c.max);
  }
  // The markers seen this frame.
  std::vector<Eigen::Index> used;
  for (size_t k = 0; k < markers_.size(); ++k) {
    const CoordinateMarker& m = markers_[k];
    if (m.weight > 0 && m.column >= 0 && m.column < take.marker_count() && take.valid(frame, m.column) &&
        take.at(frame, m.column).allFinite())
      used.push_back(static_cast<Eigen::Index>(k));
  }
  auto cost_at = [&](const Eigen::VectorXd& x) {
    forward(x);
    double c = 0;
    for (Eigen::Index k : used)
      c += markers_[k].weight * (positions_.col(k) - take.at(frame, markers_[k].column)).squaredNorm();
    for (const CoordinateTask& t : tasks_)
      if (free_index_[t.coordinate] >= 0) c += t.weight * std::pow(x[t.coordinate] - t.target, 2);
    return c;
  };
  double cost = cost_at(q);
  double lambda = 1e-6;  // warm starts sit near the answer: Gauss–Newton steps, damped when they fail
  const Eigen::Index rows = 3 * static_cast<Eigen::Index>(used.size());
  // The workspace: sized once per shape (the markers seen rarely change from frame to frame).
  Eigen::MatrixXd& Jr = ws_Jr_;
  Eigen::VectorXd& r = ws_r_;
  Jr.resize(rows, nf);
  r.resize(rows);
  for (int it = 0; it < options_.max_iterations && nf > 0; ++it) {
    result.iterations = it + 1;
    forward(q);
    jacobian(q);
    for (size_t u = 0; u < used.size(); ++u) {
      const Eigen::Index k = used[u];
      const double s = std::sqrt(markers_[k].weight);
      r.segment<3>(3 * u) = s * (positions_.col(k) - take.at(frame, markers_[k].column));
      Jr.middleRows<3>(3 * u) = s * J_.middleRows<3>(3 * k);
    }
    Eigen::MatrixXd& H = ws_H_;
    Eigen::VectorXd& g = ws_g_;
    H.noalias() = Jr.transpose() * Jr;
    g.noalias() = Jr.transpose() * r;
    for (const CoordinateTask& t : tasks_) {
      const int f = free_index_[t.coordinate];
      if (f < 0) continue;
      H(f, f) += t.weight;
      g[f] += t.weight * (q[t.coordinate] - t.target);
    }
    const double floor = 1e-12 * std::max(1.0, H.diagonal().maxCoeff());
    bool stepped = false;
    double moved = 0, decrease = 0;
    while (lambda < 1e12) {
      // Coordinates at a bound whose step would leave the range stay there (an active set,
      // grown until the step respects every bound).
      std::vector<char>& fixed = ws_fixed_;
      fixed.assign(nf, 0);
      Eigen::VectorXd& delta = ws_delta_;
      for (int pass = 0; pass < nf + 1; ++pass) {
        Eigen::MatrixXd& A = ws_A_;
        Eigen::VectorXd& b = ws_b_;
        A = H;
        b = -g;
        for (int f = 0; f < nf; ++f) {
          A(f, f) += lambda * (H(f, f) + floor) + floor;
          if (fixed[f]) A.row(f).setZero(), A.col(f).setZero(), A(f, f) = 1, b[f] = 0;
        }
        ws_ldlt_.compute(A);
        delta = ws_ldlt_.solve(b);
        bool grew = false;
        for (int f = 0; f < nf; ++f) {
          const Coordinate& c = model_.coordinates[free_[f]];
          if (fixed[f] || !c.clamped) continue;
          const double x = q[free_[f]];
          if ((x <= c.min && delta[f] < 0) || (x >= c.max && delta[f] > 0)) fixed[f] = 1, grew = true;
        }
        if (!grew) break;
      }
      if (!delta.allFinite()) {
        lambda *= 10;
        continue;
      }
      Eigen::VectorXd& trial = ws_trial_;
      trial = q;
      for (int f = 0; f < nf; ++f) {
        const Coordinate& c = model_.coordinates[free_[f]];
        trial[free_[f]] += delta[f];
        if (c.clamped) trial[free_[f]] = std::clamp(trial[free_[f]], c.min, c.max);
      }
      model_.complete(trial);
      const double trial_cost = cost_at(trial);
      if (std::isfinite(trial_cost) && trial_cost <= cost) {
        decrease = cost - trial_cost;
        moved = 0;
        for (int f = 0; f < nf; ++f) moved = std::max(moved, std::abs(trial[free_[f]] - q[free_[f]]));
        q = trial;
        cost = trial_cost;
        lambda = std::max(lambda / 10, 1e-12);
        stepped = true;
        break;
      }
      lambda *= 4;
    }
    if (!stepped || moved < options_.step_tolerance || decrease <= options_.cost_tolerance * cost) {
      result.converged = true;  // no step lowers the cost, or the steps have become negligible
      break;
    }
  }
  forward(q);
  result.cost = cost;
  result.markers = static_cast<int>(used.size());
  double sq = 0;
  for (Eigen::Index k : used) {
    const double e = (positions_.col(k) - take.at(frame, markers_[k].column)).norm();
    sq += e * e;
    if (e > result.max_error) result.max_error = e, result.worst_marker = static_cast<int>(k);
  }
  result.rms = used.empty() ? 0 : std::sqrt(sq / used.size());
}

}  // namespace animkit::ik
