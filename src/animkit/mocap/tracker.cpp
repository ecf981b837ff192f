#include "animkit/mocap/tracker.h"

#include "animkit/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "animkit/core/error.h"
#include "animkit/ik/skeleton_ik.h"
#include "animkit/ik/solve.h"
#include "animkit/mocap/pose_residuals.h"

namespace animkit::mocap {

TrackerModel::TrackerModel(const Skeleton& skeleton_in, const MarkerSet& set_in, std::vector<int> columns_in,
                           const TrackerOptions& options_in)
    : skeleton(skeleton_in), set(set_in), columns(std::move(columns_in)), options(options_in) {
  model = detail::tracker_model(skeleton, options.joints);
  for (size_t i = 0; i < set.markers.size(); ++i) {
    const MarkerSpec& s = set.markers[i];
    if (!s.offset) throw InputError("", "marker " + s.name, "has no offset: calibrate the marker set first");
    ik::Effector e;
    e.joint = s.joint;
    e.point = *s.offset;
    e.position_weight = 0;
    if (i < columns.size() && columns[i] >= 0) {
      problem.effectors.push_back(e);
      marker_of_effector.push_back(static_cast<int>(i));
    }
  }
  if (columns.size() != set.markers.size())
    throw InputError("", "marker columns", "one column per marker of the set is needed");
}

TrackerData::TrackerData(const TrackerModel& m) : problem(m.problem) {
  visible.assign(m.set.markers.size(), 0);
  effector_of_marker.assign(m.set.markers.size(), -1);
  for (size_t k = 0; k < m.marker_of_effector.size(); ++k) effector_of_marker[size_t(m.marker_of_effector[k])] = int(k);
  ws.prepare(m.model, problem);  // FK buffers for predict_markers() before the first solve
}

Tracker::Tracker(const Skeleton& skeleton, const MarkerSet& set, std::vector<int> columns,
                 const TrackerOptions& options)
    : Tracker(std::make_shared<const TrackerModel>(skeleton, set, std::move(columns), options)) {}

Tracker::Tracker(std::shared_ptr<const TrackerModel> model) : shared_(std::move(model)), data_(*shared_) {}

void Tracker::pose(const Eigen::VectorXd& q, std::vector<Transform>& locals) const {
  locals.assign(shared_->skeleton.rest.begin(), shared_->skeleton.rest.end());
  ik::pose_from_configuration(shared_->model, shared_->skeleton, q, locals);
}

void predict_markers(const TrackerModel& M, TrackerData& D, const Eigen::VectorXd& q,
                     std::vector<Eigen::Vector3d>& out) {
  ik::forward_kinematics(M.model, q, D.ws);
  // Every marker of the set, also those the take lacks (filled_markers predicts them all).
  out.resize(M.set.markers.size());
  for (size_t i = 0; i < M.set.markers.size(); ++i) {
    const MarkerSpec& s = M.set.markers[i];
    out[i] = D.ws.p[size_t(s.joint)] + D.ws.R[size_t(s.joint)] * *s.offset;
  }
}

// Rigid (Kabsch) fit of the rest-pose markers to the observed ones, applied to the root, so the
// first frame's solve starts near the answer instead of across the room.
static void align_root(const TrackerModel& M, TrackerData& D, const MarkerTrajectories& m, int frame,
                       Eigen::VectorXd& q) {
  q = M.model.neutral;
  std::vector<Eigen::Vector3d> pred;
  predict_markers(M, D, q, pred);
  Eigen::Vector3d cp = Eigen::Vector3d::Zero(), co = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < pred.size(); ++i)
    if (M.columns[i] >= 0 && m.valid(frame, M.columns[i])) {
      cp += pred[i];
      co += m.at(frame, M.columns[i]);
      ++n;
    }
  if (n == 0) return;
  cp /= n;
  co /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < pred.size(); ++i)
    if (M.columns[i] >= 0 && m.valid(frame, M.columns[i]))
      H += (pred[i] - cp) * (m.at(frame, M.columns[i]) - co).transpose();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (n >= 3) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double d = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
    R = svd.matrixV() * Eigen::Vector3d(1, 1, d).asDiagonal() * svd.matrixU().transpose();
  }
  const Eigen::Vector3d t = co - R * cp;
  // Root world = [R_o q_r | t_o + R_o q_t]; the new world is (R, t) ∘ old.
  const ik::Joint& root = M.model.joints[0];
  if (root.type != ik::JointType::Free) return;
  const Eigen::Matrix3d Ro = root.origin_rotation.toRotationMatrix();
  const Eigen::Matrix3d Rw = R * Ro;  // q_r is identity at neutral
  const Eigen::Vector3d tw = R * root.origin_translation + t;
  q.segment<3>(root.iq) = Ro.transpose() * (tw - root.origin_translation);
  q.segment<4>(root.iq + 3) = Eigen::Quaterniond(Ro.transpose() * Rw).normalized().coeffs();
}

FrameReport solve_frame(const TrackerModel& M, TrackerData& D, const MarkerTrajectories& m, int frame,
                        Eigen::VectorXd& q, bool first) {
  FrameReport rep;
  if (first || q.size() != M.model.nq) align_root(M, D, m, frame, q);
  for (size_t k = 0; k < D.problem.effectors.size(); ++k) {
    ik::Effector& e = D.problem.effectors[k];
    const size_t i = size_t(M.marker_of_effector[k]);
    const bool vis = m.valid(frame, M.columns[i]);
    e.position_weight = vis ? M.set.markers[i].weight : 0.0;
    D.visible[i] = vis;
    if (vis) e.target_position = m.at(frame, M.columns[i]);
    rep.visible += vis;
  }
  if (rep.visible == 0) return rep;  // nothing seen: hold the previous pose
  D.problem.regularization = first ? 0 : M.options.smoothness;
  D.problem.reference = q;
  ik::SolveOptions so;
  so.max_iterations = first ? M.options.first_frame_iterations : M.options.iterations;
  so.position_tolerance = 1e-7;  // least squares: never "met"; stop on stalled progress
  // Warm-started from the previous frame the step is nearly Gauss–Newton: start with little
  // damping so the first step is accepted instead of spending iterations shrinking λ.
  so.initial_damping = first ? 1e-3 : 1e-6;
  // Robust loss by iteratively reweighted least squares with Cauchy weights
  // w = w0 / (1 + (r/c)²): a mislabelled or swapped marker stops pulling. Between frames the
  // residuals change little, so each frame starts from the previous frame's weights and one
  // solve suffices; the first frame (no history) reweights `robust_passes` times.
  const int passes = first ? M.options.robust_passes + 1 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0 || !first) {
      for (size_t k = 0; k < D.problem.effectors.size(); ++k) {
        ik::Effector& e = D.problem.effectors[k];
        if (e.position_weight == 0) continue;
        const double r = (D.robust_residual.size() > k ? D.robust_residual[k] : 0.0) / M.options.robust_scale;
        e.position_weight = M.set.markers[size_t(M.marker_of_effector[k])].weight / (1 + r * r);
      }
    }
    ik::solve_dls(M.model, D.problem, so, D.ws, q, D.result);
    rep.iterations += D.result.iterations;
    D.robust_residual.resize(D.problem.effectors.size());
    for (size_t k = 0; k < D.problem.effectors.size(); ++k)
      if (D.visible[size_t(M.marker_of_effector[k])]) D.robust_residual[k] = D.result.errors[k].position;
  }
  // The frame's fit over the markers the solve uses: a marker of weight 0 (e.g. an OpenSim IK
  // task not applied) is reported per marker but is no part of the fit.
  double sum = 0;
  int fitted = 0;
  for (size_t k = 0; k < D.problem.effectors.size(); ++k) {
    const size_t i = size_t(M.marker_of_effector[k]);
    if (!m.valid(frame, M.columns[i]) || M.set.markers[i].weight <= 0) continue;
    const double r = D.result.errors[k].position;
    sum += r * r;
    ++fitted;
    if (rep.worst_marker < 0 || r > rep.max_error) rep.max_error = r, rep.worst_marker = static_cast<int>(i);
  }
  rep.rms_error = fitted ? std::sqrt(sum / fitted) : 0.0;
  return rep;
}

// Solves frames [begin, end) in order with warm starts, after `lead_in` frames before `begin`
// solved from a cold start and dropped; per-frame reports, configurations and marker errors
// (NaN: not visible) go to the frame's slots.
static void track_range(Tracker& tracker, const MarkerTrajectories& m, int begin, int end, int lead_in, TakeResult& out,
                        Eigen::MatrixXd& errors, const std::function<void(int)>& on_frame) {
  const size_t nm = tracker.marker_count();
  Eigen::VectorXd q;
  bool first = true;
  for (int f = std::max(0, begin - lead_in); f < end; ++f) {
    const FrameReport report = tracker.solve_frame(m, f, q, first);
    if (report.visible > 0) first = false;
    if (q.size() != tracker.model().nq) q = tracker.model().neutral;
    if (f < begin) continue;
    out.frames[f] = report;
    out.configurations[f] = q;
    for (size_t i = 0; i < nm; ++i)
      errors(f, static_cast<Eigen::Index>(i)) = report.visible > 0 && tracker.last_visible(i)
                                                    ? tracker.last_error(i)
                                                    : std::numeric_limits<double>::quiet_NaN();
    if (on_frame) on_frame(f);
  }
}

static void finish_take(const Tracker& tracker, const MarkerTrajectories& m, TakeResult& out,
                        const Eigen::MatrixXd& errors);

TakeResult track_take(Tracker& tracker, const MarkerTrajectories& m, const std::function<void(int)>& progress,
                      const TakeOptions& options) {
  TakeResult out;
  const auto t0 = std::chrono::steady_clock::now();
  const int nf = m.frame_count();
  out.frames.resize(nf);
  out.configurations.resize(nf);
  const size_t nm = tracker.marker_count();
  Eigen::MatrixXd errors(nf, static_cast<Eigen::Index>(nm));
  // Chunks of at least a few lead-ins each, so the thrown-away frames stay a small overhead.
  const int min_chunk = std::max(1, 4 * options.lead_in);
  const int threads = std::clamp(std::min(resolve_thread_count(options.threads), nf / min_chunk), 1, 64);
  std::atomic<int> done{0};
  // One TrackerData per further thread over the one shared TrackerModel.
  std::vector<Tracker> copies;
  copies.reserve(static_cast<size_t>(threads - 1));
  for (int c = 1; c < threads; ++c) copies.emplace_back(tracker.shared_model());
  int reported = 0;
  // Part c of the take on its own workspace; the calling thread takes part 0 and
  // reports progress (from this thread only).
  parallel_ranges(static_cast<size_t>(threads), threads, 1, [&](size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      const int first = static_cast<int>(int64_t(nf) * c / threads),
                last = static_cast<int>(int64_t(nf) * (c + 1) / threads);
      if (c == 0)
        track_range(tracker, m, first, last, options.lead_in, out, errors, [&](int) {
          reported = std::min(done.fetch_add(1, std::memory_order_relaxed) + 1, nf);
          if (progress) progress(reported);
        });
      else
        track_range(copies[c - 1], m, first, last, options.lead_in, out, errors,
                    [&](int) { done.fetch_add(1, std::memory_order_relaxed); });
    }
  });
  if (progress && reported < nf) progress(nf);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  finish_take(tracker, m, out, errors);
  return out;
}

// Per-marker statistics from the frames × markers error matrix (NaN: not visible), and the
// clip from the configurations.
static void finish_take(const Tracker& tracker, const MarkerTrajectories& m, TakeResult& out,
                        const Eigen::MatrixXd& errors) {
  const int nf = m.frame_count();
  const size_t nm = tracker.marker_count();
  out.marker_mean_error.assign(nm, 0.0);
  out.marker_missing.assign(nm, 0);
  for (size_t i = 0; i < nm; ++i) {
    int seen = 0;
    for (int f = 0; f < nf; ++f) {
      const double e = errors(f, static_cast<Eigen::Index>(i));
      if (std::isnan(e)) {
        ++out.marker_missing[i];
      } else {
        out.marker_mean_error[i] += e;
        ++seen;
      }
    }
    if (seen) out.marker_mean_error[i] /= seen;
  }

  // The clip: one LINEAR key per frame; root translation and every joint's rotation.
  const Skeleton& sk = tracker.skeleton();
  Clip& clip = out.clip;
  clip.name = "mocap";
  clip.sample_period = 1.0 / m.rate;
  std::vector<Track> rot(sk.size()), tra(sk.size());
  for (int j = 0; j < sk.size(); ++j) {
    rot[j].target = tra[j].target = j;
    rot[j].path = TrackPath::Rotation;
    rot[j].width = 4;
    tra[j].path = TrackPath::Translation;
    tra[j].width = 3;
  }
  std::vector<Transform> locals;
  for (int f = 0; f < nf; ++f) {
    tracker.pose(out.configurations[f], locals);
    const float t = static_cast<float>(f * clip.sample_period);
    for (int j = 0; j < sk.size(); ++j) {
      Quat r = locals[j].rotation;
      if (!rot[j].values.empty()) {  // one hemisphere from frame to frame
        const float* p = &rot[j].values[rot[j].values.size() - 4];
        if (p[0] * r.x() + p[1] * r.y() + p[2] * r.z() + p[3] * r.w() < 0) r.coeffs() = -r.coeffs();
      }
      rot[j].times.push_back(t);
      rot[j].values.insert(rot[j].values.end(), {r.x(), r.y(), r.z(), r.w()});
      if (sk.parents[j] < 0) {
        tra[j].times.push_back(t);
        const Vec3& x = locals[j].translation;
        tra[j].values.insert(tra[j].values.end(), {x.x(), x.y(), x.z()});
      }
    }
  }
  for (int j = 0; j < sk.size(); ++j) {
    if (sk.parents[j] < 0 && nf > 0) clip.tracks.push_back(std::move(tra[j]));
    if (nf > 0) clip.tracks.push_back(std::move(rot[j]));
  }
}

void refresh_take(Tracker& tracker, const MarkerTrajectories& m, TakeResult& take) {
  const int nf = m.frame_count();
  const size_t nm = tracker.marker_count();
  const std::vector<int>& columns = tracker.columns();
  Eigen::MatrixXd errors =
      Eigen::MatrixXd::Constant(nf, static_cast<Eigen::Index>(nm), std::numeric_limits<double>::quiet_NaN());
  std::vector<Eigen::Vector3d> pred;
  for (int f = 0; f < nf; ++f) {
    tracker.predict(take.configurations[f], pred);
    FrameReport& rep = take.frames[f];
    const int iterations = rep.iterations;
    rep = FrameReport{};
    rep.iterations = iterations;
    double sum = 0;
    int fitted = 0;
    for (size_t i = 0; i < nm; ++i) {
      if (!(columns[i] >= 0 && m.valid(f, columns[i]))) continue;
      const double r = (pred[i] - m.at(f, columns[i])).norm();
      errors(f, static_cast<Eigen::Index>(i)) = r;
      ++rep.visible;
      if (tracker.marker_set().markers[i].weight <= 0) continue;  // not part of the fit (as solve_frame)
      sum += r * r;
      ++fitted;
      if (rep.worst_marker < 0 || r > rep.max_error) rep.max_error = r, rep.worst_marker = static_cast<int>(i);
    }
    rep.rms_error = fitted ? std::sqrt(sum / fitted) : 0.0;
  }
  finish_take(tracker, m, take, errors);
}

MarkerTrajectories filled_markers(Tracker& tracker, const TakeResult& take, const MarkerTrajectories& original,
                                  const MarkerSet& set, double metres_per_unit, char up) {
  MarkerTrajectories out;
  out.names.clear();
  for (const MarkerSpec& s : set.markers) out.names.push_back(s.name);
  out.rate = original.rate;
  out.first_frame = original.first_frame;
  out.source_units.assign(1, 'm');  // (not = "m": a GCC 12 -Wstringop-overflow false positive)
  out.up_axis = up;
  const int nf = static_cast<int>(take.configurations.size());
  out.positions.resize(nf, 3 * out.names.size());
  out.valid.setConstant(nf, out.names.size(), true);
  std::vector<Eigen::Vector3d> pred;
  for (int f = 0; f < nf; ++f) {
    tracker.predict(take.configurations[f], pred);
    for (size_t i = 0; i < pred.size(); ++i) {
      Eigen::Vector3d p = pred[i] * metres_per_unit;
      if (up == 'z') p = Eigen::Vector3d(p.x(), -p.z(), p.y());  // back to Z-up
      out.positions.block<1, 3>(f, 3 * i) = p.transpose();
    }
  }
  return out;
}

}  // namespace animkit::mocap
