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

namespace animkit::mocap {

MarkerTrajectories to_skeleton_frame(const MarkerTrajectories& m, double metres_per_unit, char up) {
  MarkerTrajectories out = m;
  const double s = 1.0 / metres_per_unit;
  for (int f = 0; f < m.frame_count(); ++f)
    for (int i = 0; i < m.marker_count(); ++i) {
      Eigen::Vector3d p = m.at(f, i);
      if (up == 'z') p = Eigen::Vector3d(p.x(), p.z(), -p.y());
      out.positions.block<1, 3>(f, 3 * i) = (s * p).transpose();
    }
  out.up_axis = 'y';
  return out;
}

Tracker::Tracker(const Skeleton& skeleton, const MarkerSet& set, std::vector<int> columns, const TrackerOptions& options)
    : skeleton_(skeleton), set_(set), columns_(std::move(columns)), options_(options) {
  ik::SkeletonModelOptions mo;
  mo.root_translates = true;
  model_ = ik::model_from_skeleton(skeleton_, {}, mo);
  for (size_t i = 0; i < set_.markers.size(); ++i) {
    const MarkerSpec& s = set_.markers[i];
    if (!s.offset) throw InputError("", "marker " + s.name, "has no offset: calibrate the marker set first");
    ik::Effector e;
    e.joint = s.joint;
    e.point = *s.offset;
    e.position_weight = 0;
    problem_.effectors.push_back(e);
  }
  visible_.assign(problem_.effectors.size(), 0);
  ws_.prepare(model_, problem_);  // FK buffers for predict() before the first solve
}

void Tracker::pose(const Eigen::VectorXd& q, std::vector<Transform>& locals) const {
  locals.assign(skeleton_.rest.begin(), skeleton_.rest.end());
  ik::pose_from_configuration(model_, skeleton_, q, locals);
}

void Tracker::predict(const Eigen::VectorXd& q, std::vector<Eigen::Vector3d>& out) {
  ik::forward_kinematics(model_, q, ws_);
  out.resize(problem_.effectors.size());
  for (size_t i = 0; i < problem_.effectors.size(); ++i) out[i] = ik::effector_position(ws_, problem_.effectors[i]);
}

// Rigid (Kabsch) fit of the rest-pose markers to the observed ones, applied to the root, so the
// first frame's solve starts near the answer instead of across the room.
void Tracker::align_root(const MarkerTrajectories& m, int frame, Eigen::VectorXd& q) {
  q = model_.neutral;
  std::vector<Eigen::Vector3d> pred;
  predict(q, pred);
  Eigen::Vector3d cp = Eigen::Vector3d::Zero(), co = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < pred.size(); ++i)
    if (columns_[i] >= 0 && m.valid(frame, columns_[i])) {
      cp += pred[i];
      co += m.at(frame, columns_[i]);
      ++n;
    }
  if (n == 0) return;
  cp /= n;
  co /= n;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < pred.size(); ++i)
    if (columns_[i] >= 0 && m.valid(frame, columns_[i])) H += (pred[i] - cp) * (m.at(frame, columns_[i]) - co).transpose();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (n >= 3) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double d = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
    R = svd.matrixV() * Eigen::Vector3d(1, 1, d).asDiagonal() * svd.matrixU().transpose();
  }
  const Eigen::Vector3d t = co - R * cp;
  // Root world = [R_o q_r | t_o + R_o q_t]; the new world is (R, t) ∘ old.
  const ik::Joint& root = model_.joints[0];
  if (root.type != ik::JointType::Free) return;
  const Eigen::Matrix3d Ro = root.origin_rotation.toRotationMatrix();
  const Eigen::Matrix3d Rw = R * Ro;  // q_r is identity at neutral
  const Eigen::Vector3d tw = R * root.origin_translation + t;
  q.segment<3>(root.iq) = Ro.transpose() * (tw - root.origin_translation);
  q.segment<4>(root.iq + 3) = Eigen::Quaterniond(Ro.transpose() * Rw).normalized().coeffs();
}

FrameReport Tracker::solve_frame(const MarkerTrajectories& m, int frame, Eigen::VectorXd& q, bool first) {
  FrameReport rep;
  if (first || q.size() != model_.nq) align_root(m, frame, q);
  for (size_t i = 0; i < problem_.effectors.size(); ++i) {
    ik::Effector& e = problem_.effectors[i];
    const bool vis = columns_[i] >= 0 && m.valid(frame, columns_[i]);
    e.position_weight = vis ? set_.markers[i].weight : 0.0;
    visible_[i] = vis;
    if (vis) e.target_position = m.at(frame, columns_[i]);
    rep.visible += vis;
  }
  if (rep.visible == 0) return rep;  // nothing seen: hold the previous pose
  problem_.regularization = first ? 0 : options_.smoothness;
  problem_.reference = q;
  ik::SolveOptions so;
  so.max_iterations = first ? options_.first_frame_iterations : options_.iterations;
  so.position_tolerance = 1e-7;  // least squares: never "met"; stop on stalled progress
  // Warm-started from the previous frame the step is nearly Gauss–Newton: start with little
  // damping so the first step is accepted instead of spending iterations shrinking λ.
  so.initial_damping = first ? 1e-3 : 1e-6;
  // Robust loss by iteratively reweighted least squares with Cauchy weights
  // w = w0 / (1 + (r/c)²): a mislabelled or swapped marker stops pulling. Between frames the
  // residuals change little, so each frame starts from the previous frame's weights and one
  // solve suffices; the first frame (no history) reweights `robust_passes` times.
  const int passes = first ? options_.robust_passes + 1 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    if (pass > 0 || !first) {
      for (size_t i = 0; i < problem_.effectors.size(); ++i) {
        ik::Effector& e = problem_.effectors[i];
        if (e.position_weight == 0) continue;
        const double r = (robust_residual_.size() > i ? robust_residual_[i] : 0.0) / options_.robust_scale;
        e.position_weight = set_.markers[i].weight / (1 + r * r);
      }
    }
    ik::solve_dls(model_, problem_, so, ws_, q, result_);
    rep.iterations += result_.iterations;
    robust_residual_.resize(problem_.effectors.size());
    for (size_t i = 0; i < problem_.effectors.size(); ++i)
      if (visible_[i]) robust_residual_[i] = result_.errors[i].position;
  }
  // The frame's fit over the markers the solve uses: a marker of weight 0 (e.g. an OpenSim IK
  // task not applied) is reported per marker but is no part of the fit.
  double sum = 0;
  int fitted = 0;
  for (size_t i = 0; i < problem_.effectors.size(); ++i) {
    if (!(columns_[i] >= 0 && m.valid(frame, columns_[i])) || set_.markers[i].weight <= 0) continue;
    const double r = result_.errors[i].position;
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
      errors(f, static_cast<Eigen::Index>(i)) =
          report.visible > 0 && tracker.last_visible(i) ? tracker.last_error(i) : std::numeric_limits<double>::quiet_NaN();
    if (on_frame) on_frame(f);
  }
}

static void finish_take(const Tracker& tracker, const MarkerTrajectories& m, TakeResult& out, const Eigen::MatrixXd& errors);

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
  std::vector<Tracker> copies(static_cast<size_t>(threads - 1), tracker);
  int reported = 0;
  // Part c of the take on its own copy of the tracker; the calling thread takes part 0 and
  // reports progress (from this thread only).
  parallel_ranges(static_cast<size_t>(threads), threads, 1, [&](size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      const int first = static_cast<int>(int64_t(nf) * c / threads), last = static_cast<int>(int64_t(nf) * (c + 1) / threads);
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
static void finish_take(const Tracker& tracker, const MarkerTrajectories& m, TakeResult& out, const Eigen::MatrixXd& errors) {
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
  Eigen::MatrixXd errors = Eigen::MatrixXd::Constant(nf, static_cast<Eigen::Index>(nm), std::numeric_limits<double>::quiet_NaN());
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

MarkerTrajectories filled_markers(Tracker& tracker, const TakeResult& take, const MarkerTrajectories& original, const MarkerSet& set,
                                  double metres_per_unit, char up) {
  MarkerTrajectories out;
  out.names.clear();
  for (const MarkerSpec& s : set.markers) out.names.push_back(s.name);
  out.rate = original.rate;
  out.first_frame = original.first_frame;
  out.source_units = "m";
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
