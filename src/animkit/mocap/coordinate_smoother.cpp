#include "animkit/mocap/coordinate_smoother.h"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>

namespace animkit::mocap {
namespace {

// One frame's seen markers: r = √w / σ · (x(q) − measured), with the analytic Jacobian over
// the frame's free coordinates.
class FrameMarkers final : public ceres::CostFunction {
 public:
  FrameMarkers(ik::CoordinateIk& ik, Eigen::VectorXd q_full, std::vector<int> used, std::vector<Eigen::Vector3d> measured,
               std::vector<double> scale)
      : ik_(ik), q_(std::move(q_full)), used_(std::move(used)), measured_(std::move(measured)), scale_(std::move(scale)) {
    set_num_residuals(3 * static_cast<int>(used_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(ik_.free().size()));
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const std::vector<int>& free = ik_.free();
    const int nf = static_cast<int>(free.size());
    Eigen::VectorXd q = q_;
    for (int k = 0; k < nf; ++k) q[free[k]] = p[0][k];
    Eigen::MatrixXd J;
    if (jacobians && jacobians[0]) J = ik_.marker_jacobian(q);
    const Eigen::Matrix3Xd x = ik_.marker_positions(q);
    for (size_t u = 0; u < used_.size(); ++u) {
      const Eigen::Vector3d r = scale_[u] * (x.col(used_[u]) - measured_[u]);
      for (int c = 0; c < 3; ++c) residuals[3 * u + c] = r[c];
      if (jacobians && jacobians[0])
        for (int c = 0; c < 3; ++c)
          for (int k = 0; k < nf; ++k) jacobians[0][(3 * u + c) * nf + k] = scale_[u] * J(3 * used_[u] + c, k);
    }
    for (int i = 0; i < num_residuals(); ++i)
      if (!std::isfinite(residuals[i])) return false;
    return true;
  }

 private:
  ik::CoordinateIk& ik_;
  Eigen::VectorXd q_;  // the frame's full coordinates: locked and coupled ones follow the free
  std::vector<int> used_;
  std::vector<Eigen::Vector3d> measured_;
  std::vector<double> scale_;
};

// The free coordinates' accelerations over three consecutive frames: s ⊙ (q₀ − 2q₁ + q₂).
class Acceleration final : public ceres::CostFunction {
 public:
  explicit Acceleration(Eigen::VectorXd scale) : s_(std::move(scale)) {
    set_num_residuals(static_cast<int>(s_.size()));
    for (int k = 0; k < 3; ++k) mutable_parameter_block_sizes()->push_back(static_cast<int>(s_.size()));
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const Eigen::Index n = s_.size();
    for (Eigen::Index i = 0; i < n; ++i) residuals[i] = s_[i] * (p[0][i] - 2 * p[1][i] + p[2][i]);
    const double factor[3] = {1, -2, 1};
    for (int b = 0; b < 3; ++b)
      if (jacobians && jacobians[b]) {
        Eigen::Map<Eigen::MatrixXd>(jacobians[b], n, n).setZero();
        for (Eigen::Index i = 0; i < n; ++i) jacobians[b][i * n + i] = factor[b] * s_[i];
      }
    return true;
  }

 private:
  Eigen::VectorXd s_;
};

// A coordinate task as a residual: √w / σ · (q_c − target).
class Task final : public ceres::CostFunction {
 public:
  Task(int index, int size, double target, double scale) : k_(index), target_(target), s_(scale) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    residuals[0] = s_ * (p[0][k_] - target_);
    if (jacobians && jacobians[0]) {
      for (int i = 0; i < parameter_block_sizes()[0]; ++i) jacobians[0][i] = 0;
      jacobians[0][k_] = s_;
    }
    return true;
  }

 private:
  int k_;
  double target_, s_;
};

double frame_rms(ik::CoordinateIk& ik, const MarkerTrajectories& m, int f, const Eigen::VectorXd& q,
                 ik::CoordinateIkResult& r) {
  const Eigen::Matrix3Xd x = ik.marker_positions(q);
  double sq = 0;
  int n = 0;
  r.max_error = 0;
  r.worst_marker = -1;
  for (size_t k = 0; k < ik.markers().size(); ++k) {
    const ik::CoordinateMarker& mk = ik.markers()[k];
    if (mk.weight <= 0 || mk.column < 0 || !m.valid(f, mk.column)) continue;
    const double e = (x.col(static_cast<Eigen::Index>(k)) - m.at(f, mk.column)).norm();
    sq += e * e, ++n;
    if (e > r.max_error) r.max_error = e, r.worst_marker = static_cast<int>(k);
  }
  r.markers = n;
  r.rms = n ? std::sqrt(sq / n) : 0;
  return r.rms;
}

}  // namespace

void smooth_coordinates(ik::CoordinateIk& ik, const MarkerTrajectories& m, Eigen::MatrixXd& q,
                        std::vector<ik::CoordinateIkResult>& results, const CoordinateSmootherOptions& o,
                        CoordinateSmootherReport* report) {
  const auto start = std::chrono::steady_clock::now();
  CoordinateSmootherReport rep;
  const int frames = static_cast<int>(q.rows());
  const std::vector<int>& free = ik.free();
  const int nf = static_cast<int>(free.size());
  const CoordinateModel& cm = ik.model();
  for (int f = 0; f < frames; ++f) rep.rms_before += results[f].rms / std::max(1, frames);
  if (nf == 0 || frames < 3) {  // nothing to refine: every coordinate held, or no acceleration to see
    rep.rms_after = rep.rms_before;
    if (report) *report = rep;
    return;
  }
  Eigen::VectorXd accel_scale(nf);
  for (int k = 0; k < nf; ++k)
    accel_scale[k] = m.rate * m.rate /
                     (cm.coordinates[free[k]].rotational ? o.angular_accel_sigma : o.linear_accel_sigma);
  // OpenSim's weights are relative (10, 20, 50 …): scaled to average 1 over the weighed markers,
  // so that a marker weighs as one with σ = marker_sigma against the accelerations.
  double weight_sum = 0;
  int weighed = 0;
  for (const ik::CoordinateMarker& mk : ik.markers())
    if (mk.weight > 0 && mk.column >= 0) weight_sum += mk.weight, ++weighed;
  const double weight_scale = weighed ? weighed / weight_sum : 1.0;
  const int window = std::max(3, o.window);
  for (int begin = 0; begin < frames;) {
    const int end = std::min(frames, begin + window);
    const int held = begin == 0 ? 0 : 2;
    if (end - begin < 3) break;
    std::vector<Eigen::VectorXd> x(end - begin);
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (int f = begin; f < end; ++f) {
      Eigen::VectorXd& v = x[f - begin];
      v.resize(nf);
      for (int k = 0; k < nf; ++k) v[k] = q(f, free[k]);
      problem.AddParameterBlock(v.data(), nf);
      std::vector<int> used;
      std::vector<Eigen::Vector3d> measured;
      std::vector<double> scale;
      for (size_t k = 0; k < ik.markers().size(); ++k) {
        const ik::CoordinateMarker& mk = ik.markers()[k];
        if (mk.weight <= 0 || mk.column < 0 || !m.valid(f, mk.column)) continue;
        used.push_back(static_cast<int>(k));
        measured.push_back(m.at(f, mk.column));
        scale.push_back(std::sqrt(mk.weight * weight_scale) / o.marker_sigma);
      }
      if (!used.empty())
        problem.AddResidualBlock(new FrameMarkers(ik, q.row(f).transpose(), used, measured, scale), nullptr, v.data());
      for (const ik::CoordinateTask& t : ik.tasks())
        for (int k = 0; k < nf; ++k)
          if (free[k] == t.coordinate && t.weight > 0)
            problem.AddResidualBlock(new Task(k, nf, t.target, std::sqrt(t.weight * weight_scale) / o.marker_sigma),
                                     nullptr, v.data());
      for (int k = 0; k < nf; ++k) {
        const Coordinate& c = cm.coordinates[free[k]];
        if (!c.clamped) continue;
        problem.SetParameterLowerBound(v.data(), k, c.min);
        problem.SetParameterUpperBound(v.data(), k, c.max);
      }
      if (f - begin >= 2)
        problem.AddResidualBlock(new Acceleration(accel_scale), nullptr, x[f - begin - 2].data(), x[f - begin - 1].data(),
                                 v.data());
    }
    for (int k = 0; k < held; ++k) problem.SetParameterBlockConstant(x[k].data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = o.max_iterations;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    // The accelerations are a small part of the cost at the per-frame answer: stop on the step,
    // not on the cost's relative change.
    so.function_tolerance = 1e-12;
    so.gradient_tolerance = 1e-14;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    bool finite = summary.IsSolutionUsable();
    for (const Eigen::VectorXd& v : x) finite &= v.allFinite();
    ++rep.windows;
    if (!finite) {
      ++rep.rejected_windows;
    } else {
      if (summary.termination_type != ceres::CONVERGENCE) ++rep.unconverged_windows;
      for (int f = begin + held; f < end; ++f) {
        Eigen::VectorXd full = q.row(f).transpose();
        for (int k = 0; k < nf; ++k) full[free[k]] = x[f - begin][k];
        cm.complete(full);
        q.row(f) = full.transpose();
      }
    }
    if (end == frames) break;
    begin = end - 2;
  }
  for (int f = 0; f < frames; ++f) rep.rms_after += frame_rms(ik, m, f, q.row(f).transpose(), results[f]) / std::max(1, frames);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = rep;
}

}  // namespace animkit::mocap
