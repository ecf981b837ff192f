#include "animkit/mocap/batch_smoother.h"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "animkit/core/error.h"
#include "animkit/mocap/pose_residuals.h"

namespace animkit::mocap {
namespace {

// Local angular velocity from a to b, 2·vec(a⁻¹ b) on the near hemisphere (the rotation vector
// for the small steps between frames).
template <class T>
Eigen::Matrix<T, 3, 1> step(const T* a, const T* b) {
  const Eigen::Quaternion<T> qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
  const Eigen::Quaternion<T> d = qa.conjugate() * qb;
  const T s = d.w() < T(0) ? T(-2) : T(2);
  return s * d.vec();
}

// Angular acceleration of one joint over frames a, b, c: the change of the step.
struct AngularAcceleration {
  double weight;
  template <class T>
  bool operator()(const T* a, const T* b, const T* c, T* r) const {
    const Eigen::Matrix<T, 3, 1> e = step(b, c) - step(a, b);
    for (int k = 0; k < 3; ++k) r[k] = T(weight) * e[k];
    return true;
  }
};

// The root's linear acceleration over frames a, b, c.
struct LinearAcceleration {
  double weight;
  template <class T>
  bool operator()(const T* a, const T* b, const T* c, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = T(weight) * (a[k] - T(2) * b[k] + c[k]);
    return true;
  }
};

// The pull towards the per-frame answer.
struct Stay {
  Eigen::Quaterniond target;
  double weight;
  template <class T>
  bool operator()(const T* q, T* r) const {
    const T t[4] = {T(target.x()), T(target.y()), T(target.z()), T(target.w())};
    const Eigen::Matrix<T, 3, 1> e = step(t, q);
    for (int k = 0; k < 3; ++k) r[k] = T(weight) * e[k];
    return true;
  }
};

}  // namespace

void smooth_take(Tracker& tracker, const MarkerTrajectories& m, TakeResult& take, const SmootherOptions& o, SmootherReport* report,
                 const std::function<void(int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const ik::Model& model = tracker.model();
  if (!detail::free_and_ball_only(model)) throw InputError("", "smooth_take", "the model has joints other than a free root and balls");
  const int nf = m.frame_count();
  if (static_cast<int>(take.configurations.size()) != nf) throw InputError("", "smooth_take", "the take does not match the markers");
  if (!(o.marker_sigma > 0 && o.angular_accel_sigma > 0 && o.root_accel_sigma > 0 && o.stay_sigma > 0 && o.window >= 3))
    throw InputError("", "smooth_take", "sigmas must be positive and the window at least 3 frames");
  const MarkerSet& set = tracker.marker_set();
  const std::vector<int>& columns = tracker.columns();
  const int nm = static_cast<int>(set.markers.size());
  const std::vector<std::vector<int>> chains = detail::root_chains(model);
  std::vector<std::array<double, 3>> offsets(nm);
  for (int i = 0; i < nm; ++i)
    for (int c = 0; c < 3; ++c) offsets[i][c] = (*set.markers[i].offset)[c];
  // Residuals in units of the marker noise: an acceleration of one sigma weighs as a marker
  // residual of one marker_sigma. Per-frame accelerations: sigma / rate².
  const double dt2 = 1.0 / (m.rate * m.rate);
  const double w_ang = o.marker_sigma / (o.angular_accel_sigma * dt2);
  const double w_lin = o.marker_sigma / (o.root_accel_sigma * dt2);
  const double w_stay = o.marker_sigma / o.stay_sigma;
  SmootherReport rep;
  auto mean_frame_rms = [&] {
    double sum = 0;
    for (const FrameReport& fr : take.frames) sum += fr.rms_error;
    return nf ? sum / nf : 0.0;
  };
  rep.rms_before = mean_frame_rms();
  for (int begin = 0; begin < nf;) {
    const int end = std::min(nf, begin + o.window);
    const int held = begin == 0 ? 0 : 2;  // the previous window's last two frames
    if (end - begin < 3) break;
    std::vector<detail::PoseBlocks> pose(static_cast<size_t>(end - begin));
    for (int f = begin; f < end; ++f) pose[f - begin].from_q(model, take.configurations[f]);
    const std::vector<detail::PoseBlocks> tracked = pose;
    ceres::Problem problem;
    for (int f = begin; f < end; ++f) {
      detail::PoseBlocks& p = pose[f - begin];
      for (int i = 0; i < nm; ++i) {
        if (columns[i] < 0 || !m.valid(f, columns[i]) || set.markers[i].weight <= 0) continue;
        const std::vector<int>& chain = chains[set.markers[i].joint];
        if (model.joints[chain[0]].type != ik::JointType::Free) continue;
        detail::add_marker_residual(problem, model, chain, m.at(f, columns[i]), p, offsets[i].data(), set.markers[i].weight,
                                    o.robust_scale);
      }
    }
    for (int i = 0; i < nm; ++i)
      if (problem.HasParameterBlock(offsets[i].data())) problem.SetParameterBlockConstant(offsets[i].data());
    // Only the rotations the markers see (those in a marker residual) are refined; the others
    // keep the per-frame answer. Every refined one stays on the unit sphere (the manifold).
    for (int j = 0; j < model.size(); ++j) {
      for (int k = 0; k < end - begin; ++k) {
        double* q = pose[k].quats[j].data();
        if (!problem.HasParameterBlock(q)) continue;
        problem.SetManifold(q, new ceres::EigenQuaternionManifold);
        const auto& t = tracked[k].quats[j];
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Stay, 3, 4>(new Stay{Eigen::Quaterniond(t[3], t[0], t[1], t[2]), w_stay}),
                                 nullptr, q);
        if (k >= 2 && problem.HasParameterBlock(pose[k - 1].quats[j].data()) && problem.HasParameterBlock(pose[k - 2].quats[j].data()))
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AngularAcceleration, 3, 4, 4, 4>(new AngularAcceleration{w_ang}),
                                   nullptr, pose[k - 2].quats[j].data(), pose[k - 1].quats[j].data(), q);
      }
    }
    for (int k = 2; k < end - begin; ++k)
      if (problem.HasParameterBlock(pose[k].root_t.data()) && problem.HasParameterBlock(pose[k - 1].root_t.data()) &&
          problem.HasParameterBlock(pose[k - 2].root_t.data()))
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LinearAcceleration, 3, 3, 3, 3>(new LinearAcceleration{w_lin}), nullptr,
                                 pose[k - 2].root_t.data(), pose[k - 1].root_t.data(), pose[k].root_t.data());
    for (int k = 0; k < held; ++k) {
      if (problem.HasParameterBlock(pose[k].root_t.data())) problem.SetParameterBlockConstant(pose[k].root_t.data());
      for (auto& q : pose[k].quats)
        if (problem.HasParameterBlock(q.data())) problem.SetParameterBlockConstant(q.data());
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = o.max_iterations;
    so.num_threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    so.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    // Never a NaN out of the solver: a window that failed keeps the per-frame answer.
    bool finite = summary.IsSolutionUsable();
    for (const auto& p : pose) {
      for (double v : p.root_t) finite &= std::isfinite(v);
      for (const auto& q : p.quats)
        for (double v : q) finite &= std::isfinite(v);
    }
    if (!finite) pose = tracked;
    for (int f = begin + held; f < end; ++f) pose[f - begin].to_q(model, take.configurations[f]);
    ++rep.windows;
    if (progress) progress(end);
    if (end == nf) break;
    begin = end - 2;
  }
  refresh_take(tracker, m, take);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep.rms_after = mean_frame_rms();
  if (report) *report = rep;
}

}  // namespace animkit::mocap
