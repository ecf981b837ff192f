#include "animkit/mocap/calibrate.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <optional>

#include "animkit/core/error.h"
#include "animkit/ik/skeleton_ik.h"
#include "animkit/mocap/joint_centres.h"
#include "animkit/mocap/pose_residuals.h"
#include "animkit/mocap/tracker.h"

namespace animkit::mocap {
namespace {

using detail::MarkerResidual;
using detail::RotationPrior;

// The placement prior: √λ (offset − guess), λ pseudo-observations of the template's placement.
struct OffsetPrior {
  Eigen::Vector3d guess;
  double weight;
  template <class T>
  bool operator()(const T* o, T* r) const {
    for (int c = 0; c < 3; ++c) r[c] = T(weight) * (o[c] - T(guess[c]));
    return true;
  }
};

// The pull of a bone's length scale towards 1: √λ (s − 1).
struct ScalePrior {
  double weight;
  template <class T>
  bool operator()(const T* s, T* r) const {
    r[0] = T(weight) * (s[0] - T(1));
    return true;
  }
};

// Markers sit on the skin around their segment's bone: the centroid of a segment's marker
// offsets lies on the bone's line, √λ P⊥ mean(o) with P⊥ the projection across the bone. It
// fixes the rotation of a segment whose children carry no markers (a forearm before an
// unmarked hand: turned about its joint with its offsets turned back, nothing else moves)
// where the data cannot, and leaves the rest to the data.
class CloudCentrePrior final : public ceres::CostFunction {
 public:
  CloudCentrePrior(const Eigen::Vector3d& bone, int markers, double weight) {
    const Eigen::Vector3d b = bone.normalized();
    P_ = weight / markers * (Eigen::Matrix3d::Identity() - b * b.transpose());
    for (int i = 0; i < markers; ++i) mutable_parameter_block_sizes()->push_back(3);
    set_num_residuals(3);
  }
  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const int n = static_cast<int>(parameter_block_sizes().size());
    for (int i = 0; i < n; ++i) sum += Eigen::Map<const Eigen::Vector3d>(p[i]);
    Eigen::Map<Eigen::Vector3d>{residual} = P_ * sum;
    for (int i = 0; jacobians && i < n; ++i)
      if (jacobians[i]) Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>{jacobians[i]} = P_;
    return true;
  }

 private:
  Eigen::Matrix3d P_;
};

// The direction of a segment's bone in its joint's frame: towards its children, when they lie
// one way (within 30°); none for a segment that branches (a pelvis, a chest) or ends.
std::optional<Eigen::Vector3d> bone_direction(const Skeleton& sk, int j) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> dirs;
  for (int c = 0; c < sk.size(); ++c)
    if (sk.parents[c] == j && sk.rest[c].translation.norm() > 0)
      dirs.push_back(sk.rest[c].translation.cast<double>().normalized()), sum += dirs.back();
  if (dirs.empty() || sum.norm() == 0) return std::nullopt;
  for (const Eigen::Vector3d& d : dirs)
    if (d.dot(sum.normalized()) < std::cos(M_PI / 6)) return std::nullopt;
  return sum.normalized();
}

// A joint centre's pseudo-marker at one frame: the centre's information shared among the
// `uses` calibration frames it enters, in units of one marker's (σ_marker), at most one
// marker's worth in any direction (its error is the soft tissue's as much as the fit's).
Eigen::Matrix3d centre_metric(const Eigen::Matrix3d& information, int uses, double marker_sigma) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(information * (marker_sigma * marker_sigma / uses));
  const Eigen::Vector3d w = es.eigenvalues().cwiseMax(0.0).cwiseSqrt().cwiseMin(1.0);
  return es.eigenvectors() * w.asDiagonal() * es.eigenvectors().transpose();
}

// The frames calibrated on: a given range evenly spaced; with none (last_frame < 0), the
// frames from first_frame on that look least alike, the take's range of motion wherever it is.
std::vector<int> calibration_frames(const MarkerTrajectories& m, const std::vector<int>& columns,
                                    const CalibrationOptions& o) {
  const int nf = m.frame_count();
  const int first = std::clamp(o.first_frame, 0, std::max(0, nf - 1));
  if (o.last_frame < 0) {
    std::vector<int> frames = diverse_frames(m, columns, first, nf - 1, o.max_frames);
    if (frames.empty()) throw InputError("", "--calibrate", "the frame range is empty");
    return frames;
  }
  const int last = std::min(o.last_frame, nf - 1);
  if (last < first) throw InputError("", "--calibrate", "the frame range is empty");
  const int count = std::min(o.max_frames, last - first + 1);
  std::vector<int> frames;
  for (int k = 0; k < count; ++k)
    frames.push_back(first + static_cast<int>(std::llround(double(k) * (last - first) / std::max(1, count - 1))));
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

}  // namespace

Skeleton scale_bones(const Skeleton& skeleton, const std::vector<double>& scales) {
  if (static_cast<int>(scales.size()) != skeleton.size())
    throw std::invalid_argument("scale_bones: one scale per joint");
  Skeleton out = skeleton;
  for (int j = 0; j < out.size(); ++j)
    if (out.parents[j] >= 0) out.rest[j].translation *= static_cast<float>(scales[out.parents[j]]);
  return out;
}

MarkerSet calibrate_markers(const Skeleton& sk, const MarkerSet& input, const std::vector<int>& columns,
                            const MarkerTrajectories& m, const CalibrationOptions& o, CalibrationReport* report) {
  if (o.bone_scales)
    throw std::invalid_argument("calibrate_markers: bone scales need calibrate(), which returns the scaled skeleton");
  return calibrate(sk, input, columns, m, o, report).set;
}

Calibration calibrate(const Skeleton& sk, const MarkerSet& input, const std::vector<int>& input_columns,
                      const MarkerTrajectories& input_markers, const CalibrationOptions& options,
                      CalibrationReport* report) {
  // A set that places some markers nowhere (names and joints only) has the most to learn from
  // the frames: it takes more of them, and the functional joint centres hold its skeleton.
  bool names_only = false;
  for (const MarkerSpec& s : input.markers) names_only |= !s.offset && !s.guess;
  CalibrationOptions o = options;
  if (o.max_frames <= 0) o.max_frames = names_only ? 120 : 60;
  const std::vector<int> frames = calibration_frames(input_markers, input_columns, o);
  // The placement prior as a count of pseudo-observations: λ = (σ_marker / σ_guess)².
  const double marker_sigma = o.marker_sigma > 0 ? o.marker_sigma : 0.5 * o.robust_scale;

  // Functional joint centres join the markers as pseudo-markers at their joints (offset 0,
  // known): they hold the skeleton where the joints turn inside the marker cloud, so that the
  // free offsets cannot absorb the pose.
  // Only where the set places nothing: a template's guesses or given offsets already say where
  // the markers sit, and the centres' soft-tissue bias would only pull them off (the template
  // solve of CMU 01_01 went from 44 to 54 mm with them).
  std::vector<JointCentre> centres;
  if (o.joint_centres && names_only) {
    JointCentreOptions jo;
    jo.first_frame = o.first_frame;
    jo.last_frame = o.last_frame;
    jo.max_rms = 4 * marker_sigma;
    centres = functional_joint_centres(sk, input, input_columns, input_markers, jo);
  }
  const int real_markers = static_cast<int>(input.markers.size());
  std::vector<int> centre_uses(centres.size(), 0);
  for (size_t k = 0; k < centres.size(); ++k)
    for (int f : frames) centre_uses[k] += centres[k].valid(f);
  MarkerSet set = input;
  std::vector<int> columns = input_columns;
  MarkerTrajectories with_centres;
  if (!centres.empty()) {
    with_centres = input_markers;
    const int mc = input_markers.marker_count(), nc = static_cast<int>(centres.size());
    with_centres.positions.conservativeResize(Eigen::NoChange, 3 * (mc + nc));
    with_centres.valid.conservativeResize(Eigen::NoChange, mc + nc);
    for (int k = 0; k < nc; ++k) {
      const JointCentre& c = centres[k];
      with_centres.names.push_back("@" + sk.names[c.joint]);
      with_centres.positions.middleCols(3 * (mc + k), 3) = c.positions;
      for (int f = 0; f < input_markers.frame_count(); ++f) with_centres.valid(f, mc + k) = c.valid(f);
      MarkerSpec spec;
      spec.name = with_centres.names.back();
      spec.joint_name = sk.names[c.joint];
      spec.joint = c.joint;
      spec.offset = Eigen::Vector3d::Zero();
      // The per-frame IK weighs it isotropically: as far as its least measured direction.
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c.information);
      spec.weight = o.centre_weight * std::min(1.0, std::sqrt(std::max(0.0, es.eigenvalues()[0]) * marker_sigma *
                                                              marker_sigma / std::max(1, centre_uses[k])));
      set.markers.push_back(std::move(spec));
      columns.push_back(mc + k);
    }
  }
  const MarkerTrajectories& m = centres.empty() ? input_markers : with_centres;
  auto centre_of = [&](int i) { return i >= real_markers ? &centres[i - real_markers] : nullptr; };
  std::vector<char> free_offset(set.markers.size());
  // A marker rides on its segment: start it half-way along the joint's bone (towards its
  // first child), the likeliest place, rather than at the joint itself, which would pull every
  // segment's origin onto its markers and start the alternation in a distorted pose.
  std::vector<int> first_child(sk.size(), -1);
  for (int j = sk.size() - 1; j >= 0; --j)
    if (sk.parents[j] >= 0) first_child[sk.parents[j]] = j;
  for (size_t i = 0; i < set.markers.size(); ++i) {
    free_offset[i] = (!set.markers[i].offset || o.refine_known) && !centre_of(static_cast<int>(i));
    if (!set.markers[i].offset && set.markers[i].guess) {
      set.markers[i].offset = *set.markers[i].guess;
    } else if (!set.markers[i].offset) {
      const int c = first_child[set.markers[i].joint];
      set.markers[i].offset =
          c >= 0 ? Eigen::Vector3d(0.5 * sk.rest[c].translation.cast<double>()) : Eigen::Vector3d::Zero();
    }
  }
  const int nm = static_cast<int>(set.markers.size());
  // Two kinds of prior: a template's guess for an unknown offset (guess_sigma), and the given
  // offset itself when refine_known re-fits it (known_sigma: a subject calibration is trusted
  // more than a template, and the session's frames only adjust it).
  std::vector<Eigen::Vector3d> prior_centre(nm, Eigen::Vector3d::Zero());
  std::vector<double> prior_lambda(nm, 0.0);
  for (int i = 0; i < nm; ++i) {
    if (!free_offset[i]) continue;  // (the joint centres' pseudo-markers among them)
    const MarkerSpec& in = input.markers[i];
    if (!in.offset && in.guess && o.guess_sigma > 0) {
      prior_centre[i] = *in.guess;
      prior_lambda[i] = std::pow(marker_sigma / o.guess_sigma, 2);
    } else if (in.offset && o.known_sigma > 0) {
      prior_centre[i] = *in.offset;
      prior_lambda[i] = std::pow(marker_sigma / o.known_sigma, 2);
    }
  }
  auto prior_of = [&](int i) { return prior_lambda[i] > 0; };

  // 1. Alternate: poses by per-frame IK with the current offsets, then each free offset in
  //    closed form as the mean of R_jᵀ (observed − p_j) over the frames where it is seen.
  TrackerOptions to;
  to.first_frame_iterations = 40;
  to.iterations = 20;
  to.joints = o.joints;
  std::vector<Eigen::VectorXd> q(frames.size());
  ik::Workspace ws;
  ik::Problem empty;
  const int work = o.alternations + o.max_iterations;
  for (int round = 0; round < o.alternations; ++round) {
    if (o.progress) o.progress(round, work);
    Tracker tracker(sk, set, columns, to);
    for (size_t k = 0; k < frames.size(); ++k)
      tracker.solve_frame(m, frames[k], q[k], /*first=*/round == 0 && k == 0 ? true : q[k].size() == 0);
    const ik::Model& model = tracker.model();
    ws.prepare(model, empty);
    std::vector<Eigen::Vector3d> sum(nm, Eigen::Vector3d::Zero());
    std::vector<int> seen(nm, 0);
    for (size_t k = 0; k < frames.size(); ++k) {
      ik::forward_kinematics(model, q[k], ws);
      for (int i = 0; i < nm; ++i) {
        if (!free_offset[i] || columns[i] < 0 || !m.valid(frames[k], columns[i])) continue;
        const int j = set.markers[i].joint;
        sum[i] += ws.R[j].transpose() * (m.at(frames[k], columns[i]) - ws.p[j]);
        ++seen[i];
      }
    }
    // With a placement prior the closed form is the prior-weighted mean.
    for (int i = 0; i < nm; ++i) {
      if (!free_offset[i]) continue;
      if (prior_of(i))
        set.markers[i].offset = (sum[i] + prior_lambda[i] * prior_centre[i]) / (seen[i] + prior_lambda[i]);
      else if (seen[i])
        set.markers[i].offset = sum[i] / seen[i];
    }
  }

  // 2. Joint refinement with Ceres: poses of the calibration frames and free offsets together.
  const ik::Model model = detail::tracker_model(sk, o.joints);
  // Parameter storage: per frame, root translation and one quaternion per joint.
  const int nj = model.size();
  std::vector<detail::PoseBlocks> pose(frames.size());
  std::vector<std::array<double, 3>> offsets(nm);
  for (size_t k = 0; k < frames.size(); ++k) pose[k].from_q(model, q[k]);
  for (int i = 0; i < nm; ++i)
    for (int c = 0; c < 3; ++c) offsets[i][c] = (*set.markers[i].offset)[c];

  // Per-segment length scales: one block per segment that carries markers of its own or a
  // child at least 15% of the longest bone away (an unmarked spine or neck link). A short
  // unmarked segment (an OpenSim talus between shank and foot, the ulna's link to the radius)
  // scales with its parent: its own scale would barely move anything, and trade the
  // neighbours' lengths along directions the frames barely see.
  std::vector<double> scale(nj, 1.0);
  std::vector<double*> scale_block;
  if (o.global_scale && !o.bone_scales) {
    scale_block.assign(nj, &scale[0]);  // one block: every segment, the skeleton's unit
  } else if (o.bone_scales) {
    scale_block.assign(nj, nullptr);
    std::vector<double> reach(nj, 0.0);  // longest child translation of each segment
    double longest = 0;
    for (int j = 0; j < nj; ++j)
      if (const int p = model.joints[j].parent; p >= 0) {
        reach[p] = std::max(reach[p], model.joints[j].origin_translation.norm());
        longest = std::max(longest, reach[p]);
      }
    for (int i = 0; i < nm; ++i)  // markers in the file that count
      if (columns[i] >= 0 && set.markers[i].weight > 0)
        scale_block[set.markers[i].joint] = &scale[set.markers[i].joint];
    for (int j = 0; j < nj; ++j) {  // parents first
      if (scale_block[j]) continue;
      if (reach[j] >= 0.15 * longest)
        scale_block[j] = &scale[j];
      else if (model.joints[j].parent >= 0)
        scale_block[j] = scale_block[model.joints[j].parent];
    }
  }

  ceres::Problem problem;
  int report_centre_residuals = 0;
  const std::vector<std::vector<int>> chains = detail::root_chains(model);
  // Every marker residual with its blocks, to evaluate the plain (unrobustified) RMS before and
  // after the solve. The functors live in the problem's cost functions.
  std::vector<std::pair<const MarkerResidual*, std::vector<double*>>> evaluated;
  auto sum_of_squares = [&] {
    double sum = 0;
    for (const auto& [f, blocks] : evaluated) {
      double r[3];
      (*f)(blocks.data(), r);
      sum += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    }
    return sum;
  };
  for (size_t k = 0; k < frames.size(); ++k) {
    for (int i = 0; i < nm; ++i) {
      if (columns[i] < 0 || !m.valid(frames[k], columns[i]) || set.markers[i].weight <= 0) continue;
      const int j = set.markers[i].joint;
      const std::vector<int>& chain = chains[j];
      if (model.joints[chain[0]].type != ik::JointType::Free) continue;
      std::vector<double*> blocks;
      const JointCentre* centre = centre_of(i);
      Eigen::Matrix3d metric;
      if (centre)
        metric = centre_metric(centre->information_at(frames[k]), centre_uses[i - real_markers], marker_sigma);
      const MarkerResidual* f = detail::add_marker_residual(
          problem, model, chain, m.at(frames[k], columns[i]), pose[k], offsets[i].data(),
          centre ? o.centre_weight : set.markers[i].weight, o.robust_scale, &blocks, scale_block,
          centre ? &metric : nullptr);
      if (!centre) evaluated.emplace_back(f, std::move(blocks));  // the RMS reported is the markers'
      else ++report_centre_residuals;
    }
  }
  const int residuals = static_cast<int>(evaluated.size());
  const double before = sum_of_squares();
  if (residuals == 0) throw InputError("", "--calibrate", "no visible markers in the calibration frames");
  for (size_t k = 0; k < frames.size(); ++k)
    for (int j = 0; j < nj; ++j)
      if (problem.HasParameterBlock(pose[k].quats[j].data()) && model.joints[j].type != ik::JointType::Fixed) {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<RotationPrior, 3, 4>(new RotationPrior{o.rotation_prior}), nullptr,
            pose[k].quats[j].data());
        problem.SetManifold(pose[k].quats[j].data(), new ceres::EigenQuaternionManifold);
      }
  for (int i = 0; i < nm; ++i)
    if (!free_offset[i] && problem.HasParameterBlock(offsets[i].data()))
      problem.SetParameterBlockConstant(offsets[i].data());
  detail::hold_joint_freedoms(problem, model, pose);
  for (int i = 0; i < nm; ++i)
    if (prior_of(i) && problem.HasParameterBlock(offsets[i].data()))
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<OffsetPrior, 3, 3>(
                                   new OffsetPrior{prior_centre[i], std::sqrt(prior_lambda[i])}),
                               nullptr, offsets[i].data());

  // The segments' marker clouds centred on their bones, λ = (σ_marker / σ_cloud)²: one
  // pseudo-observation per segment.
  const double cloud_sigma = o.cloud_sigma == 0 ? 1.5 * o.robust_scale : o.cloud_sigma;
  if (cloud_sigma > 0) {
    std::vector<std::vector<double*>> segment_offsets(nj);
    for (int i = 0; i < real_markers; ++i)  // the markers the set places nothing for
      if (free_offset[i] && !input.markers[i].offset && !input.markers[i].guess &&
          problem.HasParameterBlock(offsets[i].data()))
        segment_offsets[set.markers[i].joint].push_back(offsets[i].data());
    for (int j = 0; j < nj; ++j)
      if (const auto bone = bone_direction(sk, j); bone && !segment_offsets[j].empty())
        problem.AddResidualBlock(new CloudCentrePrior(*bone, static_cast<int>(segment_offsets[j].size()),
                                                      marker_sigma / cloud_sigma),
                                 nullptr, segment_offsets[j]);
  }

  // The scales' prior, λ = (σ_marker / σ_scale)² (one pseudo-observation, as for the
  // placement prior: the frames decide wherever they can), and their bounds.
  const bool scaled = o.bone_scales || o.global_scale;
  for (int j = 0; j < nj && scaled; ++j)
    if (scale_block[j] == &scale[j] && problem.HasParameterBlock(scale_block[j])) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ScalePrior, 1, 1>(new ScalePrior{marker_sigma / o.scale_sigma}), nullptr,
          scale_block[j]);
      problem.SetParameterLowerBound(scale_block[j], 0, o.min_scale);
      problem.SetParameterUpperBound(scale_block[j], 0, o.max_scale);
    }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = 2;
  so.logging_type = ceres::SILENT;
  // Progress through Ceres' iterations (its callbacks run on the calling thread).
  struct Progress final : ceres::IterationCallback {
    const CalibrationOptions& o;
    int work;
    explicit Progress(const CalibrationOptions& opt, int w) : o(opt), work(w) {}
    ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
      o.progress(o.alternations + std::min(it.iteration, o.max_iterations), work);
      return ceres::SOLVER_CONTINUE;
    }
  } ceres_progress(o, work);
  if (o.progress) so.callbacks.push_back(&ceres_progress);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (o.progress) o.progress(work, work);

  // Offsets in the scaled segment's frame: the solve's offset times the segment's scale.
  for (int i = 0; i < nm; ++i)
    set.markers[i].offset =
        (scaled && scale_block[set.markers[i].joint] ? *scale_block[set.markers[i].joint] : 1.0) *
        Eigen::Vector3d(offsets[i][0], offsets[i][1], offsets[i][2]);
  set.markers.resize(real_markers);  // the pseudo-markers of the joint centres served their purpose
  if (report) {
    report->frames_used = static_cast<int>(frames.size());
    report->centre_residuals = report_centre_residuals;
    for (const JointCentre& c : centres) report->joint_centres.push_back({sk.names[c.joint], c.rms, c.spread});
    report->rms_before = std::sqrt(before / residuals);
    // Ceres' final cost is robustified; the plain RMS at the solution, over the same residuals.
    report->rms_after = std::sqrt(sum_of_squares() / residuals);
    report->ceres_iterations = static_cast<int>(summary.iterations.size());
    report->ceres_summary = summary.BriefReport();
    report->converged = summary.termination_type == ceres::CONVERGENCE;
  }
  Calibration out;
  out.bone_scales = scale;
  for (int j = 0; j < nj && scaled; ++j)
    if (scale_block[j]) out.bone_scales[j] = *scale_block[j];  // a segment sharing its parent's scale
  out.set = std::move(set);
  out.skeleton = scale_bones(sk, out.bone_scales);
  return out;
}

MarkerSet fit_offsets_to_motion(const Skeleton& sk, const MarkerSet& input, const std::vector<int>& columns,
                                const MarkerTrajectories& m, const Clip& motion, double motion_rate, int first,
                                int last, const Eigen::Isometry3d& motion_to_markers) {
  if (!(motion_rate > 0)) throw InputError("", "motion rate", "must be positive");
  first = std::max(first, 0);
  last = std::min(last, m.frame_count() - 1);
  MarkerSet set = input;
  const size_t nm = set.markers.size();
  std::vector<Eigen::Vector3d> sum(nm, Eigen::Vector3d::Zero());
  std::vector<int> seen(nm, 0);
  SamplingCursor cursor;
  cursor.reset(motion);
  std::vector<Transform> locals;
  std::vector<std::vector<float>> weights(sk.size());
  std::vector<Mat4> local(sk.size()), world(sk.size());
  for (int f = first; f <= last; ++f) {
    locals.assign(sk.rest.begin(), sk.rest.end());
    sample_clip(motion, static_cast<float>(motion.start_time() + f / motion_rate), Extrapolation::Clamp, cursor, locals,
                weights);
    local_matrices(locals, local);
    local_to_model(sk.parents, local, world);
    for (size_t i = 0; i < nm; ++i) {
      if (columns[i] < 0 || !m.valid(f, columns[i])) continue;
      const Eigen::Matrix4d W = world[set.markers[i].joint].cast<double>();
      const Eigen::Matrix3d R = motion_to_markers.linear() * W.block<3, 3>(0, 0);
      const Eigen::Vector3d p = motion_to_markers * Eigen::Vector3d(W.block<3, 1>(0, 3));
      sum[i] += R.transpose() * (m.at(f, columns[i]) - p);
      ++seen[i];
    }
  }
  for (size_t i = 0; i < nm; ++i)
    if (seen[i]) set.markers[i].offset = sum[i] / seen[i];
  return set;
}

}  // namespace animkit::mocap
