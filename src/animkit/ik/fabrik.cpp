// FABRIK on the joint positions of each effector's chain; the joints then follow the points.
#include <algorithm>
#include <cmath>

#include "animkit/ik/detail.h"
#include "animkit/ik/limits.h"

namespace animkit::ik {

namespace {

/// Rotates joint j (after FK) so that the point `cur` (attached below it) moves towards `want`,
/// within the joint's axis and limits.
void follow(const Model& model, Workspace& ws, int j, const Eigen::Vector3d& cur, const Eigen::Vector3d& want,
            Eigen::Ref<Eigen::VectorXd> q) {
  const Joint& jt = model.joints[j];
  const detail::Pair pair{cur - ws.p[j], want - ws.p[j], 1};
  if (pair.a.squaredNorm() < 1e-24 || pair.b.squaredNorm() < 1e-24) return;
  if (jt.type == JointType::Hinge) {
    q[jt.iq] = std::clamp(q[jt.iq] + detail::best_hinge_angle(ws.R[j] * jt.axis, &pair, 1), jt.lower, jt.upper);
  } else if (jt.type == JointType::Ball || jt.type == JointType::Free) {
    detail::rotate_ball_joint(model, ws, j, detail::best_rotation(&pair, 1), q);
  } else if (jt.type == JointType::Slide) {
    q[jt.iq] = std::clamp(q[jt.iq] + (ws.R[j] * jt.axis).dot(want - cur), jt.lower, jt.upper);
  }
}

}  // namespace

void solve_fabrik(const Model& model, const Problem& problem, const SolveOptions& o, Workspace& ws,
                  Eigen::Ref<Eigen::VectorXd> q, Result& result) {
  detail::begin(model, problem, ws, q, result);
  std::vector<EffectorError>& errors = result.errors;
  std::vector<int>& chain = ws.chain;              // joints of one effector's path, root first
  std::vector<Eigen::Vector3d>& pts = ws.points;   // distinct pivots along it, then the effector point
  std::vector<Eigen::Vector3d>& cur = ws.points2;  // the same points at the current FK
  std::vector<double>& len = ws.lengths;
  std::vector<int>& group = ws.groups;  // chain joint → index of its point
  auto attempt = [&](Eigen::Ref<Eigen::VectorXd> q, const detail::Budget& budget, detail::Best& best) {
    forward_kinematics(model, q, ws);
    double cost = effector_residuals(problem, ws, errors), best_before = cost;
    best.offer(q, cost);
    int stale = 0;
    for (int it = 0; it < o.max_iterations; ++it) {
      if (detail::converged(problem, o, errors)) return true;
      if (budget.expired()) break;
      ++result.iterations;
      for (const Effector& e : problem.effectors) {
        forward_kinematics(model, q, ws);
        // The path from the topmost movable joint (its pivot stays put) down to the effector.
        chain.clear();
        int base = -1;
        for (int j = e.joint; j >= 0; j = model.joints[j].parent)
          if (model.joints[j].nv > 0 && !ws.locked[model.joints[j].iv]) base = j;
        if (base < 0) continue;
        for (int j = e.joint; j >= 0 && j != model.joints[base].parent; j = model.joints[j].parent) chain.push_back(j);
        std::reverse(chain.begin(), chain.end());
        pts.clear();
        group.assign(chain.size(), 0);
        for (size_t k = 0; k < chain.size(); ++k) {
          const Eigen::Vector3d& p = ws.p[chain[k]];
          if (pts.empty() || (p - pts.back()).norm() > 1e-9) pts.push_back(p);
          group[k] = static_cast<int>(pts.size()) - 1;
        }
        const Eigen::Vector3d x = effector_position(ws, e);
        if ((x - pts.back()).norm() > 1e-9) pts.push_back(x);
        const int np = static_cast<int>(pts.size());
        if (e.use_position && np >= 2) {
          cur = pts;
          len.resize(np - 1);
          double total = 0;
          for (int k = 0; k + 1 < np; ++k) total += len[k] = (pts[k + 1] - pts[k]).norm();
          const Eigen::Vector3d root = pts[0], t = e.target_position;
          if ((t - root).norm() >= total) {
            // Out of reach: straighten towards the target.
            const Eigen::Vector3d d = (t - root).normalized();
            for (int k = 0; k + 1 < np; ++k) pts[k + 1] = pts[k] + len[k] * d;
          } else {
            pts[np - 1] = t;  // forward reaching
            for (int k = np - 2; k >= 0; --k) {
              const Eigen::Vector3d d = pts[k] - pts[k + 1];
              const double n = d.norm();
              pts[k] =
                  pts[k + 1] + (n > 1e-15 ? Eigen::Vector3d(d * (len[k] / n)) : Eigen::Vector3d(cur[k] - cur[k + 1]));
            }
            pts[0] = root;  // backward reaching
            for (int k = 0; k + 1 < np; ++k) {
              const Eigen::Vector3d d = pts[k + 1] - pts[k];
              const double n = d.norm();
              if (n > 1e-15) pts[k + 1] = pts[k] + d * (len[k] / n);
            }
          }
          // Joints follow, root first: each turns the next distinct point (at the current FK)
          // towards where FABRIK put it.
          for (size_t k = 0; k < chain.size(); ++k) {
            const int j = chain[k];
            if (model.joints[j].nv == 0 || ws.locked[model.joints[j].iv]) continue;
            const int g = group[k] + 1;
            if (g >= np) continue;
            forward_kinematics(model, q, ws);
            const Eigen::Vector3d now = g < static_cast<int>(chain.size()) && g <= group.back()
                                            ? ws.p[chain[std::find(group.begin(), group.end(), g) - group.begin()]]
                                            : effector_position(ws, e);
            follow(model, ws, j, now, pts[g], q);
          }
        }
        if (e.use_orientation) {
          // The effector's own joint (or its nearest movable ancestor) turns the frame.
          forward_kinematics(model, q, ws);
          int j = e.joint;
          while (j >= 0 && (model.joints[j].nv == 0 || ws.locked[model.joints[j].iv])) j = model.joints[j].parent;
          if (j >= 0) {
            const Joint& jt = model.joints[j];
            const Eigen::Matrix3d Rt = e.target_orientation.toRotationMatrix();
            detail::Pair pairs[3];
            for (int k = 0; k < 3; ++k) pairs[k] = {ws.R[e.joint].col(k), Rt.col(k), 1};
            if (jt.type == JointType::Hinge)
              q[jt.iq] =
                  std::clamp(q[jt.iq] + detail::best_hinge_angle(ws.R[j] * jt.axis, pairs, 3), jt.lower, jt.upper);
            else if (jt.type == JointType::Ball || jt.type == JointType::Free)
              detail::rotate_ball_joint(model, ws, j, detail::best_rotation(pairs, 3), q);
          }
        }
      }
      forward_kinematics(model, q, ws);
      const double next = effector_residuals(problem, ws, errors);
      best.offer(q, next);
      // FABRIK is not monotone once joint axes and limits bend the points off their lines:
      // stop after a run of iterations without a new best, keeping the best.
      stale = next < best_before ? 0 : stale + 1;
      best_before = std::min(best_before, next);
      if (stale >= 8) break;
      cost = next;
    }
    return detail::converged(problem, o, errors);
  };
  detail::run_attempts(model, problem, o, ws, q, result, attempt);
}

}  // namespace animkit::ik
