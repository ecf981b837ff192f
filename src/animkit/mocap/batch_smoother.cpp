#include "animkit/mocap/batch_smoother.h"

#include "animkit/core/parallel.h"

#include <ceres/ceres.h>

#include <atomic>
#include <chrono>
#include <functional>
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

namespace {

// Everything a window's problem reads, shared read-only by the threads.
struct WindowSetup {
  const ik::Model& model;
  const MarkerSet& set;
  const std::vector<int>& columns;
  const MarkerTrajectories& m;
  const std::vector<std::vector<int>>& chains;
  const SmootherOptions& o;
  double w_ang, w_lin, w_stay;
  // Windows whose solve stopped at Ceres' iteration limit, and those whose result was refused
  // (not finite: they keep the per-frame solve). Counted from every thread.
  mutable std::atomic<int> unconverged{0}, rejected{0};
};

// Refines frames [begin, end) of `configurations` as one Ceres problem, holding the first
// `held_front` and the last `held_back` frames fixed (already refined by a neighbouring window:
// their poses carry the continuity across the boundary). Returns false (and changes nothing)
// if the solve failed or left a non-finite value: never a NaN out of the solver.
bool solve_window(const WindowSetup& w, int begin, int end, int held_front, int held_back,
                  std::vector<Eigen::VectorXd>& configurations) {
  const ik::Model& model = w.model;
  const SmootherOptions& o = w.o;
  const int nm = static_cast<int>(w.set.markers.size());
  std::vector<std::array<double, 3>> offsets(nm);
  for (int i = 0; i < nm; ++i)
    for (int c = 0; c < 3; ++c) offsets[i][c] = (*w.set.markers[i].offset)[c];
  std::vector<detail::PoseBlocks> pose(static_cast<size_t>(end - begin));
  for (int f = begin; f < end; ++f) pose[f - begin].from_q(model, configurations[f]);
  const std::vector<detail::PoseBlocks> tracked = pose;
  ceres::Problem problem;
  for (int f = begin; f < end; ++f) {
    detail::PoseBlocks& p = pose[f - begin];
    for (int i = 0; i < nm; ++i) {
      if (w.columns[i] < 0 || !w.m.valid(f, w.columns[i]) || w.set.markers[i].weight <= 0) continue;
      const std::vector<int>& chain = w.chains[w.set.markers[i].joint];
      if (model.joints[chain[0]].type != ik::JointType::Free) continue;
      detail::add_marker_residual(problem, model, chain, w.m.at(f, w.columns[i]), p, offsets[i].data(),
                                  w.set.markers[i].weight, o.robust_scale);
    }
  }
  for (int i = 0; i < nm; ++i)
    if (problem.HasParameterBlock(offsets[i].data())) problem.SetParameterBlockConstant(offsets[i].data());
  detail::hold_joint_freedoms(problem, model, pose);
  // Only the rotations the markers see (those in a marker residual) are refined; the others
  // keep the per-frame answer. Every refined one stays on the unit sphere (the manifold).
  for (int j = 0; j < model.size(); ++j) {
    for (int k = 0; k < end - begin; ++k) {
      double* q = pose[k].quats[j].data();
      if (!problem.HasParameterBlock(q) || model.joints[j].type == ik::JointType::Fixed) continue;
      problem.SetManifold(q, new ceres::EigenQuaternionManifold);
      const auto& t = tracked[k].quats[j];
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<Stay, 3, 4>(new Stay{Eigen::Quaterniond(t[3], t[0], t[1], t[2]), w.w_stay}),
          nullptr, q);
      if (k >= 2 && problem.HasParameterBlock(pose[k - 1].quats[j].data()) &&
          problem.HasParameterBlock(pose[k - 2].quats[j].data()))
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<AngularAcceleration, 3, 4, 4, 4>(new AngularAcceleration{w.w_ang}), nullptr,
            pose[k - 2].quats[j].data(), pose[k - 1].quats[j].data(), q);
    }
  }
  for (int k = 2; k < end - begin; ++k)
    if (problem.HasParameterBlock(pose[k].root_t.data()) && problem.HasParameterBlock(pose[k - 1].root_t.data()) &&
        problem.HasParameterBlock(pose[k - 2].root_t.data()))
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<LinearAcceleration, 3, 3, 3, 3>(new LinearAcceleration{w.w_lin}), nullptr,
          pose[k - 2].root_t.data(), pose[k - 1].root_t.data(), pose[k].root_t.data());
  auto hold = [&](int k) {
    if (problem.HasParameterBlock(pose[k].root_t.data())) problem.SetParameterBlockConstant(pose[k].root_t.data());
    for (auto& q : pose[k].quats)
      if (problem.HasParameterBlock(q.data())) problem.SetParameterBlockConstant(q.data());
  };
  for (int k = 0; k < held_front; ++k) hold(k);
  for (int k = end - begin - held_back; k < end - begin; ++k) hold(k);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 1;  // the parallelism is over windows
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  bool finite = summary.IsSolutionUsable();
  for (const auto& p : pose) {
    for (double v : p.root_t) finite &= std::isfinite(v);
    for (const auto& q : p.quats)
      for (double v : q) finite &= std::isfinite(v);
  }
  if (!finite) {
    ++w.rejected;
    return false;
  }
  if (summary.termination_type != ceres::CONVERGENCE) ++w.unconverged;
  for (int f = begin + held_front; f < end - held_back; ++f) pose[f - begin].to_q(model, configurations[f]);
  return true;
}

// The windows of frames [first, last) in order, each holding the previous one's last two
// frames; `done` counts the frames finished.
int solve_chain(const WindowSetup& w, int first, int last, std::vector<Eigen::VectorXd>& configurations,
                std::atomic<int>& done, const std::function<void()>& after_window) {
  int windows = 0;
  for (int begin = first; begin < last;) {
    const int end = std::min(last, begin + w.o.window);
    const int held = begin == first ? 0 : 2;
    if (end - begin < 3) break;
    solve_window(w, begin, end, held, 0, configurations);
    ++windows;
    done += end - begin - held;
    if (after_window) after_window();
    if (end == last) break;
    begin = end - 2;
  }
  return windows;
}

}  // namespace

void smooth_take(Tracker& tracker, const MarkerTrajectories& m, TakeResult& take, const SmootherOptions& o,
                 SmootherReport* report, const std::function<void(int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const ik::Model& model = tracker.model();
  if (!detail::pose_blocks_hold(model))
    throw InputError("", "smooth_take", "the model has a sliding joint");
  const int nf = m.frame_count();
  if (static_cast<int>(take.configurations.size()) != nf)
    throw InputError("", "smooth_take", "the take does not match the markers");
  if (!(o.marker_sigma > 0 && o.angular_accel_sigma > 0 && o.root_accel_sigma > 0 && o.stay_sigma > 0 && o.window >= 6))
    throw InputError("", "smooth_take", "sigmas must be positive and the window at least 6 frames");
  const std::vector<std::vector<int>> chains = detail::root_chains(model);
  // Residuals in units of the marker noise: an acceleration of one sigma weighs as a marker
  // residual of one marker_sigma. Per-frame accelerations: sigma / rate².
  const double dt2 = 1.0 / (m.rate * m.rate);
  const WindowSetup w{model,
                      tracker.marker_set(),
                      tracker.columns(),
                      m,
                      chains,
                      o,
                      o.marker_sigma / (o.angular_accel_sigma * dt2),
                      o.marker_sigma / (o.root_accel_sigma * dt2),
                      o.marker_sigma / o.stay_sigma};
  SmootherReport rep;
  auto mean_frame_rms = [&] {
    double sum = 0;
    for (const FrameReport& fr : take.frames) sum += fr.rms_error;
    return nf ? sum / nf : 0.0;
  };
  rep.rms_before = mean_frame_rms();
  // Parallel over chains of windows, one per thread, each over a consecutive part of the take;
  // then one window across every seam between parts, holding two refined frames at each end,
  // so that a seam is joined as any two windows are. Parts shorter than four windows are not
  // worth a seam.
  const int parts = std::max(1, std::min(resolve_thread_count(o.threads), nf / (4 * o.window)));
  std::vector<int> bounds;
  for (int p = 0; p <= parts; ++p) bounds.push_back(static_cast<int>(static_cast<long long>(nf) * p / parts));
  std::atomic<int> done{0};
  std::vector<int> windows(parts, 0);
  // The calling thread takes the first part and reports progress (from this thread only).
  parallel_ranges(static_cast<size_t>(parts), parts, 1, [&](size_t b, size_t e) {
    for (size_t p = b; p < e; ++p)
      windows[p] = solve_chain(w, bounds[p], bounds[p + 1], take.configurations, done,
                               p == 0 ? std::function<void()>([&] {
                                 if (progress) progress(std::min(nf, done.load()));
                               })
                                      : std::function<void()>());
  });
  for (int n : windows) rep.windows += n;
  for (int p = 1; p < parts; ++p) {
    const int begin = std::max(0, bounds[p] - o.window / 2), end = std::min(nf, bounds[p] + o.window / 2);
    solve_window(w, begin, end, 2, 2, take.configurations);
    ++rep.windows;
  }
  if (progress) progress(nf);
  refresh_take(tracker, m, take);
  rep.unconverged_windows = w.unconverged;
  rep.rejected_windows = w.rejected;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep.rms_after = mean_frame_rms();
  if (report) *report = rep;
}

}  // namespace animkit::mocap
