// Inverse kinematics: analytic cases (planar two-link arm, full reach, beyond reach), limits,
// Jacobians against finite differences for every joint type, determinism, degenerate input,
// the benchmark chains' FK against their stored targets, full-body and two-bone solves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "../test_support.h"
#include "animkit/ik/limits.h"
#include "animkit/io/ik_chains.h"
#include "animkit/ik/skeleton_ik.h"
#include "animkit/ik/kinematics_internal.h"
#include "animkit/ik/solve.h"
#include "animkit/scene/procedural_character.h"

namespace animkit::ik {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
using Eigen::VectorXd;

const Solver kIterative[] = {Solver::DampedLeastSquares, Solver::JacobianTranspose, Solver::GradientDescent,
                             Solver::CCD, Solver::FABRIK};

/// A planar arm in the XY plane: hinges about Z with links along X of the given lengths, and
/// a fixed "tip" at the end of the last link.
Model planar_arm(std::initializer_list<double> lengths, double lower = -INFINITY, double upper = INFINITY) {
  Model m;
  int parent = -1;
  double prev = 0;
  int k = 0;
  for (double l : lengths) {
    Joint j;
    j.name = "j" + std::to_string(k++);
    j.parent = parent;
    j.type = JointType::Hinge;
    j.axis = Vector3d::UnitZ();
    j.origin_translation = Vector3d(prev, 0, 0);
    j.lower = lower;
    j.upper = upper;
    parent = m.add_joint(j);
    prev = l;
  }
  Joint tip;
  tip.name = "tip";
  tip.parent = parent;
  tip.type = JointType::Fixed;
  tip.origin_translation = Vector3d(prev, 0, 0);
  m.add_joint(tip);
  m.finalize();
  return m;
}

Problem reach(const Model& m, const Vector3d& target, const char* joint = "tip") {
  Problem p;
  Effector e;
  e.joint = m.find(joint);
  e.target_position = target;
  p.effectors.push_back(e);
  return p;
}

/// A model with one joint of every type, each offset so that every column matters.
Model mixed_model() {
  Model m;
  Joint free;
  free.name = "root";
  free.type = JointType::Free;
  free.origin_rotation = Quaterniond(Eigen::AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()));
  m.add_joint(free);
  Joint ball;
  ball.name = "ball";
  ball.parent = 0;
  ball.type = JointType::Ball;
  ball.origin_translation = Vector3d(0.1, 0.4, -0.2);
  m.add_joint(ball);
  Joint hinge;
  hinge.name = "hinge";
  hinge.parent = 1;
  hinge.type = JointType::Hinge;
  hinge.axis = Vector3d(0.2, 1, 0.3).normalized();
  hinge.origin_translation = Vector3d(0.5, 0, 0.1);
  hinge.origin_rotation = Quaterniond(Eigen::AngleAxisd(-0.7, Vector3d::UnitX()));
  m.add_joint(hinge);
  Joint slide;
  slide.name = "slide";
  slide.parent = 2;
  slide.type = JointType::Slide;
  slide.axis = Vector3d(1, 0, 1).normalized();
  slide.origin_translation = Vector3d(0, 0.3, 0.2);
  m.add_joint(slide);
  Joint fixed;
  fixed.name = "tip";
  fixed.parent = 3;
  fixed.type = JointType::Fixed;
  fixed.origin_translation = Vector3d(0.2, 0.1, 0.05);
  m.add_joint(fixed);
  m.finalize();
  return m;
}

VectorXd some_configuration(const Model& m, std::uint64_t seed) {
  Random rng(seed);
  VectorXd q(m.nq);
  std::vector<unsigned char> none(m.nv, 0);
  random_configuration(m, rng, m.neutral, none, q);
  for (const Joint& j : m.joints)
    if (j.type == JointType::Free)
      q.segment<3>(j.iq) = Vector3d(0.3, -0.2, 0.5);
    else if (j.type == JointType::Slide)
      q[j.iq] = 0.15;
  return q;
}

// --- Model and kinematics -------------------------------------------------------------------

TEST(IkModel, LayoutAndValidation) {
  const Model m = mixed_model();
  EXPECT_EQ(m.nq, 7 + 4 + 1 + 1);
  EXPECT_EQ(m.nv, 6 + 3 + 1 + 1);
  EXPECT_EQ(m.find("hinge"), 2);
  EXPECT_EQ(m.find("nope"), -1);
  Model bad = planar_arm({1, 1});
  bad.joints[1].lower = 1;
  bad.joints[1].upper = -1;
  test::expect_input_error([&] { bad.finalize(); }, {"j1", "lower limit"});
  Model zero_axis = planar_arm({1});
  zero_axis.joints[0].axis.setZero();
  test::expect_input_error([&] { zero_axis.finalize(); }, {"j0", "axis"});
  Model order = planar_arm({1, 1});
  order.joints[0].parent = 1;
  test::expect_input_error([&] { order.finalize(); }, {"does not precede"});
}

TEST(IkKinematics, JacobianMatchesFiniteDifferencesForEveryJointType) {
  const Model m = mixed_model();
  Workspace ws;
  Problem p;
  Effector e;
  e.joint = m.find("tip");
  e.point = Vector3d(0.05, -0.1, 0.2);
  e.use_orientation = true;
  p.effectors.push_back(e);
  ws.prepare(m, p);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const VectorXd q = some_configuration(m, seed);
    forward_kinematics(m, q, ws);
    Eigen::MatrixXd J(6, m.nv);
    const Vector3d x0 = effector_position(ws, e);
    const Eigen::Matrix3d R0 = ws.R[e.joint];
    point_jacobian(m, ws, e.joint, x0, J);
    const double h = 1e-7;
    for (int v = 0; v < m.nv; ++v) {
      VectorXd dq = VectorXd::Zero(m.nv), q1(m.nq);
      dq[v] = h;
      integrate(m, q, dq, q1);
      forward_kinematics(m, q1, ws);
      const Vector3d dx = (effector_position(ws, e) - x0) / h;
      const Vector3d dw = log_rotation(ws.R[e.joint] * R0.transpose()) / h;
      EXPECT_LT((dx - J.col(v).head<3>()).norm(), 1e-5)
          << "linear column " << v << " (" << to_string(m.joints[m.dof_joint[v]].type) << ")";
      EXPECT_LT((dw - J.col(v).tail<3>()).norm(), 1e-5)
          << "angular column " << v << " (" << to_string(m.joints[m.dof_joint[v]].type) << ")";
    }
  }
}

TEST(IkKinematics, FastSinCosMatchesLibm) {
  double worst = 0;
  for (double x = -40; x <= 40; x += 1e-3 * M_PI) {
    for (double y : {x, x * 1e3, x + 1e-9}) {
      double s, c;
      sincos_fast(y, s, c);
      worst = std::max({worst, std::abs(s - std::sin(y)), std::abs(c - std::cos(y))});
    }
  }
  EXPECT_LT(worst, 4e-16);
  double s, c;
  sincos_fast(1e9, s, c);  // beyond the fast range: libm
  EXPECT_EQ(s, std::sin(1e9));
  sincos_fast(NAN, s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
  sincos_fast(-0.0, s, c);
  EXPECT_EQ(s, 0.0);
  EXPECT_EQ(c, 1.0);
}

TEST(IkKinematics, AxisAlignedHingesAndBranchesMatchAPlainTransformProduct) {
  // Hinges about ±X, ±Y, ±Z (the FK's two-column fast path), an oblique hinge, a slide and a
  // ball, with placements rotated and a branch whose parent is not the previous joint: the FK
  // against a plain product of Isometry3d per joint.
  Model m;
  const Vector3d axes[] = {Vector3d::UnitX(),
                           -Vector3d::UnitY(),
                           Vector3d::UnitZ(),
                           -Vector3d::UnitX(),
                           Vector3d::UnitY(),
                           -Vector3d::UnitZ(),
                           Vector3d(1, -2, 0.5).normalized()};
  for (int k = 0; k < 7; ++k) {
    Joint j;
    j.name = "h" + std::to_string(k);
    j.parent = k == 5 ? 2 : k - 1;  // h5 branches off h2
    j.type = JointType::Hinge;
    j.axis = axes[k];
    j.origin_translation = Vector3d(0.1 * k, 0.3, -0.2 + 0.05 * k);
    j.origin_rotation = Quaterniond(Eigen::AngleAxisd(0.3 * k - 0.8, Vector3d(k, 1, 2).normalized()));
    m.add_joint(j);
  }
  Joint slide;
  slide.name = "slide";
  slide.parent = 6;
  slide.type = JointType::Slide;
  slide.axis = Vector3d::UnitY();
  slide.origin_translation = Vector3d(0.2, 0, 0);
  m.add_joint(slide);
  Joint ball;
  ball.name = "ball";
  ball.parent = 7;
  ball.type = JointType::Ball;
  ball.origin_translation = Vector3d(0, 0.1, 0.3);
  ball.origin_rotation = Quaterniond(Eigen::AngleAxisd(0.4, Vector3d::UnitZ()));
  m.add_joint(ball);
  m.finalize();
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    VectorXd q = some_configuration(m, seed);
    for (int k = 0; k < 7; ++k) q[m.joints[k].iq] = 3.0 * std::sin(1.7 * seed + k);  // beyond ±π as well
    Workspace ws;
    forward_kinematics(m, q, ws);
    std::vector<Eigen::Isometry3d> T(m.size());
    for (int j = 0; j < m.size(); ++j) {
      const Joint& jt = m.joints[j];
      Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
      local.translate(jt.origin_translation);
      local.rotate(jt.origin_rotation);
      if (jt.type == JointType::Hinge) local.rotate(Eigen::AngleAxisd(q[jt.iq], jt.axis));
      if (jt.type == JointType::Slide) local.translate(jt.axis * q[jt.iq]);
      if (jt.type == JointType::Ball)
        local.rotate(Quaterniond(q[jt.iq + 3], q[jt.iq], q[jt.iq + 1], q[jt.iq + 2]).normalized());
      T[j] = jt.parent < 0 ? local : T[jt.parent] * local;
      EXPECT_LT((ws.p[j] - T[j].translation()).norm(), 1e-14) << jt.name;
      EXPECT_LT((ws.R[j] - T[j].rotation()).norm(), 1e-14) << jt.name;
    }
  }
}

TEST(IkKinematics, IntegrateAndDifferenceAreInverse) {
  const Model m = mixed_model();
  const VectorXd q0 = some_configuration(m, 7), q1 = some_configuration(m, 8);
  VectorXd d(m.nv), back(m.nq);
  difference(m, q0, q1, d);
  integrate(m, q0, d, back);
  Workspace ws, ws2;
  forward_kinematics(m, q1, ws);
  forward_kinematics(m, back, ws2);
  for (int j = 0; j < m.size(); ++j) {
    EXPECT_LT((ws.p[j] - ws2.p[j]).norm(), 1e-12);
    EXPECT_LT((ws.R[j] - ws2.R[j]).norm(), 1e-12);
  }
}

// --- Limits ---------------------------------------------------------------------------------

TEST(IkLimits, SwingTwistDecomposition) {
  const Vector3d axis = Vector3d(0.3, 1, -0.2).normalized();
  Random rng(42);
  for (int i = 0; i < 200; ++i) {
    const Quaterniond q =
        Quaterniond(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    Quaterniond s, t;
    swing_twist(q, axis, s, t);
    EXPECT_LT((s * t).angularDistance(q), 1e-12);
    EXPECT_LT(t.vec().cross(axis).norm(), 1e-12) << "twist is about the axis";
    EXPECT_LT(std::abs(s.vec().dot(axis)), 1e-12) << "swing is perpendicular to the axis";
  }
  double sw, tw;
  swing_twist_angles(Quaterniond(Eigen::AngleAxisd(0.4, axis)), axis, sw, tw);
  EXPECT_NEAR(tw, 0.4, 1e-12);
  EXPECT_NEAR(sw, 0, 1e-12);
}

TEST(IkLimits, ProjectionLandsInsideSwingTwistAndEulerLimits) {
  BallLimits st;
  st.kind = BallLimits::Kind::SwingTwist;
  st.twist_axis = Vector3d::UnitY();
  st.swing_max = 0.6;
  st.twist_min = -0.3;
  st.twist_max = 0.5;
  BallLimits eu;
  eu.kind = BallLimits::Kind::Euler;
  eu.euler_axes = {2, 0, 1};
  eu.euler_min = Vector3d(-0.5, -1.0, -0.2);
  eu.euler_max = Vector3d(0.7, 0.3, 0.4);
  Random rng(3);
  for (int i = 0; i < 300; ++i) {
    const Quaterniond q =
        Quaterniond(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    for (const BallLimits* l : {&st, &eu}) {
      const Quaterniond p = project_ball(q, *l);
      EXPECT_TRUE(ball_within_limits(p, *l, 1e-9));
      if (ball_within_limits(q, *l, 0)) EXPECT_LT(p.angularDistance(q), 1e-9) << "inside stays put";
    }
  }
}

// --- Analytic cases -------------------------------------------------------------------------

TEST(IkAnalytic, PlanarTwoLinkArmMatchesTheClosedForm) {
  const double l1 = 1.0, l2 = 0.7;
  const Model m = planar_arm({l1, l2});
  for (const Vector3d target : {Vector3d(1.2, 0.5, 0), Vector3d(-0.4, 1.1, 0), Vector3d(0.5, -0.6, 0)}) {
    // Closed form (elbow sign chosen by the solver; both satisfy the same cosine).
    const double c2 = (target.squaredNorm() - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    for (Solver s : kIterative) {
      SolveOptions o;
      o.solver = s;
      o.max_iterations = 5000;
      o.position_tolerance = 1e-9;
      Workspace ws;
      VectorXd q = m.neutral;
      q[1] = 0.3;  // start bent, away from the singular straight arm
      const Result r = solve(m, reach(m, target), o, ws, q);
      EXPECT_EQ(r.status, Status::Converged) << to_string(s);
      EXPECT_NEAR(std::cos(q[1]), c2, 1e-6) << to_string(s);
      const double q1 = std::atan2(target.y(), target.x()) - std::atan2(l2 * std::sin(q[1]), l1 + l2 * std::cos(q[1]));
      EXPECT_NEAR(std::remainder(q[0] - q1, 2 * M_PI), 0, 1e-6) << to_string(s);
    }
  }
}

TEST(IkAnalytic, TargetAtFullReach) {
  const Model m = planar_arm({1.0, 0.7});
  const Vector3d target = 1.7 * Vector3d(std::cos(0.8), std::sin(0.8), 0);
  for (Solver s : {Solver::DampedLeastSquares, Solver::CCD, Solver::FABRIK}) {
    SolveOptions o;
    o.solver = s;
    o.max_iterations = 2000;
    o.position_tolerance = 1e-5;
    Workspace ws;
    VectorXd q = m.neutral;
    q[1] = 0.5;
    const Result r = solve(m, reach(m, target), o, ws, q);
    if (s == Solver::CCD) {
      // CCD crawls near the straight (singular) arm: it gets close and reports it stalled.
      EXPECT_LT(r.errors[0].position, 1e-3);
      EXPECT_NE(r.status, Status::Unreachable);
      continue;
    }
    EXPECT_EQ(r.status, Status::Converged) << to_string(s) << " error " << r.errors[0].position;
    EXPECT_NEAR(std::remainder(q[0], 2 * M_PI), 0.8, 1e-2) << to_string(s);
    EXPECT_NEAR(std::remainder(q[1], 2 * M_PI), 0, 2e-2) << to_string(s);
  }
}

TEST(IkAnalytic, BeyondReachStraightensTowardsTheTarget) {
  const Model m = planar_arm({1.0, 0.7, 0.4});
  const Vector3d target(-2, 3, 0);  // 3.6 away, reach 2.1
  for (Solver s : kIterative) {
    SolveOptions o;
    o.solver = s;
    o.max_iterations = 3000;
    Workspace ws;
    VectorXd q = m.neutral;
    q[1] = 0.4;
    q[2] = -0.3;
    const Result r = solve(m, reach(m, target), o, ws, q);
    EXPECT_EQ(r.status, Status::Unreachable) << to_string(s);
    EXPECT_TRUE(q.allFinite()) << to_string(s);
    EXPECT_NEAR(r.errors[0].position, target.norm() - 2.1, 2e-3) << to_string(s);
    forward_kinematics(m, q, ws);
    const Vector3d tip = ws.p[m.find("tip")];
    EXPECT_GT(tip.normalized().dot(target.normalized()), 1 - 1e-5)
        << to_string(s) << ": the chain points at the target";
  }
}

// --- Limits are never violated --------------------------------------------------------------

TEST(IkLimits, EverySolverRespectsHingeLimits) {
  const Model m = planar_arm({0.5, 0.4, 0.3, 0.2}, -0.6, 0.9);
  Random rng(11);
  for (int i = 0; i < 30; ++i) {
    const Vector3d target(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), 0);
    for (Solver s : kIterative) {
      SolveOptions o;
      o.solver = s;
      o.max_iterations = 200;
      o.max_restarts = 2;
      Workspace ws;
      VectorXd q = m.neutral;
      solve(m, reach(m, target), o, ws, q);
      EXPECT_TRUE(within_limits(m, q, 0)) << to_string(s) << " target " << target.transpose() << " q " << q.transpose();
    }
  }
}

TEST(IkLimits, BallLimitsHoldOnASkeleton) {
  const Scene character = make_procedural_character();
  Model m = model_from_skeleton(character.skeleton);
  for (Joint& j : m.joints) {
    j.ball.kind = BallLimits::Kind::SwingTwist;
    j.ball.swing_max = 0.8;
    j.ball.twist_min = -0.2;
    j.ball.twist_max = 0.3;
  }
  m.finalize();
  Problem p;
  for (const char* name : {"LeftHand", "RightFoot"}) {
    Effector e;
    e.joint = m.find(name);
    e.target_position = Vector3d(0.6, 1.8, 0.5);  // far: pushes every joint to its limits
    p.effectors.push_back(e);
  }
  for (Solver s : kIterative) {
    SolveOptions o;
    o.solver = s;
    o.max_iterations = 100;
    Workspace ws;
    VectorXd q = m.neutral;
    const Result r = solve(m, p, o, ws, q);
    int bad = -1;
    EXPECT_TRUE(within_limits(m, q, 1e-9, &bad)) << to_string(s) << " joint " << bad;
    EXPECT_NE(r.status, Status::Converged);
  }
}

// --- The benchmark chains -------------------------------------------------------------------

struct ChainTargets {
  ChainDescription chain;
  std::vector<std::vector<double>> rows;  // idx, q…, p(3), quat xyzw(4), seed…
};

std::vector<ChainTargets> bench_chains(int rows_per_chain) {
  const std::string dir = test::shared_path("bench/ik");
  std::vector<ChainTargets> out;
  for (ChainDescription& c : load_ik_chains(dir + "/chains.json")) {
    ChainTargets ct{std::move(c), {}};
    std::ifstream in(dir + "/" + ct.chain.targets_file);
    std::string line;
    std::getline(in, line);
    while (static_cast<int>(ct.rows.size()) < rows_per_chain && std::getline(in, line)) {
      std::vector<double> v;
      std::stringstream ss(line);
      std::string x;
      while (std::getline(ss, x, ',')) v.push_back(std::strtod(x.c_str(), nullptr));
      ct.rows.push_back(v);
    }
    out.push_back(std::move(ct));
  }
  return out;
}

TEST(IkChains, ForwardKinematicsReproducesTheStoredTargets) {
  for (const ChainTargets& ct : bench_chains(50)) {
    const Model m = model_from_chain(ct.chain);
    const int dof = static_cast<int>(ct.chain.joints.size());
    ASSERT_EQ(m.nv, dof);
    Workspace ws;
    for (const auto& row : ct.rows) {
      VectorXd q = Eigen::Map<const VectorXd>(row.data() + 1, dof);
      forward_kinematics(m, q, ws);
      const int tip = m.find("tip");
      const Vector3d p(row[1 + dof], row[2 + dof], row[3 + dof]);
      const Quaterniond r(row[7 + dof], row[4 + dof], row[5 + dof], row[6 + dof]);
      EXPECT_LT((ws.p[tip] - p).norm(), 1e-12) << ct.chain.name;
      EXPECT_LT(Quaterniond(ws.R[tip]).angularDistance(r), 1e-9) << ct.chain.name;
    }
  }
}

TEST(IkChains, DampedLeastSquaresSolvesPoseTargetsInsideLimits) {
  for (const ChainTargets& ct : bench_chains(40)) {
    const Model m = model_from_chain(ct.chain);
    const int dof = static_cast<int>(ct.chain.joints.size());
    Problem p;
    Effector e;
    e.joint = m.find("tip");
    e.use_orientation = true;
    p.effectors.push_back(e);
    SolveOptions o;
    o.max_iterations = 30;
    o.max_restarts = 200;  // deterministic: no time budget
    Workspace ws;
    Result r;
    int ok = 0;
    for (const auto& row : ct.rows) {
      p.effectors[0].target_position = Vector3d(row[1 + dof], row[2 + dof], row[3 + dof]);
      p.effectors[0].target_orientation =
          Quaterniond(row[7 + dof], row[4 + dof], row[5 + dof], row[6 + dof]).normalized();
      VectorXd q = Eigen::Map<const VectorXd>(row.data() + 8 + dof, dof);  // the random seed
      solve(m, p, o, ws, q, r);
      EXPECT_TRUE(within_limits(m, q, 0)) << ct.chain.name;
      ok += r.status == Status::Converged && r.errors[0].position < 1e-5 && r.errors[0].orientation < 1e-4;
    }
    EXPECT_EQ(ok, static_cast<int>(ct.rows.size())) << ct.chain.name;
  }
}

// --- Determinism ----------------------------------------------------------------------------

TEST(IkDeterminism, SameInputSameBits) {
  const ChainTargets ct = bench_chains(5)[0];
  const Model m = model_from_chain(ct.chain);
  const int dof = static_cast<int>(ct.chain.joints.size());
  for (Solver s : kIterative) {
    Problem p;
    Effector e;
    e.joint = m.find("tip");
    e.use_orientation = true;
    p.effectors.push_back(e);
    SolveOptions o;
    o.solver = s;
    o.max_restarts = 3;
    for (const auto& row : ct.rows) {
      p.effectors[0].target_position = Vector3d(row[1 + dof], row[2 + dof], row[3 + dof]);
      p.effectors[0].target_orientation =
          Quaterniond(row[7 + dof], row[4 + dof], row[5 + dof], row[6 + dof]).normalized();
      Workspace ws1, ws2;
      VectorXd q1 = Eigen::Map<const VectorXd>(ct.chain.seed_mid.data(), dof), q2 = q1;
      const Result r1 = solve(m, p, o, ws1, q1);
      solve(m, p, o, ws1, q2);  // a warm workspace gives the same answer too
      const Result r2 = solve(m, p, o, ws2, q1 = Eigen::Map<const VectorXd>(ct.chain.seed_mid.data(), dof));
      EXPECT_EQ(std::memcmp(q1.data(), q2.data(), sizeof(double) * dof), 0) << to_string(s);
      EXPECT_EQ(r1.iterations, r2.iterations) << to_string(s);
      EXPECT_EQ(r1.errors[0].position, r2.errors[0].position) << to_string(s);
    }
  }
}

TEST(IkDeterminism, DampedLeastSquaresWithRestartsIsBitIdenticalFiniteAndInsideLimits) {
  // The benchmark's settings (restarts from random seeds, 3-D and 6-D) without the time budget,
  // so the run is deterministic: two workspaces, the same bits; no NaN; limits held exactly;
  // the counters within their bounds.
  for (const ChainTargets& ct : bench_chains(25)) {
    const Model m = model_from_chain(ct.chain);
    const int dof = static_cast<int>(ct.chain.joints.size());
    for (const bool six_d : {true, false}) {
      Problem p;
      Effector e;
      e.joint = m.find("tip");
      e.use_orientation = six_d;
      p.effectors.push_back(e);
      SolveOptions o;
      o.max_iterations = 30;
      o.max_restarts = 100;
      o.position_tolerance = 0.5e-5;
      o.orientation_tolerance = 0.5e-4;
      Workspace ws1, ws2;
      for (const auto& row : ct.rows) {
        p.effectors[0].target_position = Vector3d(row[1 + dof], row[2 + dof], row[3 + dof]);
        p.effectors[0].target_orientation =
            Quaterniond(row[7 + dof], row[4 + dof], row[5 + dof], row[6 + dof]).normalized();
        o.seed = 0x5EED0000u + static_cast<std::uint64_t>(row[0]);
        VectorXd q1 = Eigen::Map<const VectorXd>(row.data() + 8 + dof, dof), q2 = q1;
        const Result r1 = solve(m, p, o, ws1, q1);
        const Result r2 = solve(m, p, o, ws2, q2);
        ASSERT_TRUE(q1.allFinite()) << ct.chain.name;
        EXPECT_EQ(std::memcmp(q1.data(), q2.data(), sizeof(double) * dof), 0) << ct.chain.name;
        EXPECT_EQ(r1.iterations, r2.iterations);
        EXPECT_EQ(r1.restarts, r2.restarts);
        EXPECT_TRUE(within_limits(m, q1, 0)) << ct.chain.name;
        EXPECT_EQ(r1.status, Status::Converged) << ct.chain.name << " target " << row[0] << (six_d ? " 6D" : " 3D");
        EXPECT_LE(r1.restarts, o.max_restarts);
        EXPECT_LE(r1.iterations, (o.max_restarts + 1) * o.max_iterations);
        EXPECT_TRUE(std::isfinite(r1.cost));
      }
    }
  }
}

TEST(IkRestarts, EveryIterativeSolverHonoursMaxRestartsOnAnUnreachableTarget) {
  // One driver runs the restarts of every iterative solver: an unreachable target uses every
  // restart allowed, none more, and the best effort is finite, inside the limits, reported
  // unreachable.
  const Model m = planar_arm({1.0, 0.8}, -2.0, 2.0);
  const Problem p = reach(m, Vector3d(3, 1, 0));
  for (Solver s : kIterative) {
    for (int restarts : {0, 3}) {
      SolveOptions o;
      o.solver = s;
      o.max_iterations = 100;
      o.max_restarts = restarts;
      Workspace ws;
      VectorXd q = m.neutral;
      const Result r = solve(m, p, o, ws, q);
      EXPECT_EQ(r.restarts, restarts) << to_string(s);
      EXPECT_TRUE(q.allFinite()) << to_string(s);
      EXPECT_TRUE(within_limits(m, q, 0)) << to_string(s);
      EXPECT_EQ(r.status, Status::Unreachable) << to_string(s);
      EXPECT_NEAR(r.errors[0].position, (Vector3d(3, 1, 0).norm() - 1.8), 1e-2) << to_string(s);
    }
  }
}

TEST(IkDls, TwoEffectorsOnABranchingChainAndFewerJointsThanRows) {
  // Two position effectors (6 rows, the fixed-size path with several effectors) on a Y-shaped
  // tree whose second branch does not follow its parent in index order.
  Model m;
  auto hinge = [&](const char* name, int parent, const Vector3d& axis, const Vector3d& at) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.type = JointType::Hinge;
    j.axis = axis;
    j.origin_translation = at;
    j.lower = -2.5;
    j.upper = 2.5;
    return m.add_joint(j);
  };
  auto fixed = [&](const char* name, int parent, const Vector3d& at) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.type = JointType::Fixed;
    j.origin_translation = at;
    return m.add_joint(j);
  };
  const int root = hinge("root", -1, Vector3d::UnitZ(), Vector3d::Zero());
  const int spine = hinge("spine", root, -Vector3d::UnitY(), Vector3d(0, 0, 0.5));
  const int left = hinge("left", spine, Vector3d::UnitX(), Vector3d(0, 0.3, 0.4));
  fixed("left_tip", left, Vector3d(0, 0.5, 0));
  const int right = hinge("right", spine, Vector3d(0.3, 0.2, 1).normalized(), Vector3d(0, -0.3, 0.4));
  const int right2 = hinge("right2", right, Vector3d::UnitX(), Vector3d(0, -0.4, 0));
  fixed("right_tip", right2, Vector3d(0, -0.3, 0.1));
  m.finalize();
  VectorXd q_goal(m.nq);
  q_goal << 0.4, -0.3, 0.8, -0.6, 0.5;
  Workspace ws;
  forward_kinematics(m, q_goal, ws);
  Problem p;
  for (const char* tip : {"left_tip", "right_tip"}) {
    Effector e;
    e.joint = m.find(tip);
    e.target_position = ws.p[e.joint];
    p.effectors.push_back(e);
  }
  SolveOptions o;
  o.max_restarts = 20;
  VectorXd q = m.neutral;
  const Result r = solve(m, p, o, ws, q);
  EXPECT_EQ(r.status, Status::Converged);
  EXPECT_LT(r.errors[0].position, 1e-5);
  EXPECT_LT(r.errors[1].position, 1e-5);
  EXPECT_TRUE(within_limits(m, q, 0));
  // Fewer free coordinates than residual rows (one joint left, a 6-D target): the JᵀJ form.
  Problem p6 = p;
  p6.effectors.resize(1);
  p6.effectors[0].use_orientation = true;
  p6.effectors[0].target_orientation = Quaterniond(ws.R[p6.effectors[0].joint]);
  p6.locked = {root, spine};
  VectorXd q6 = q_goal;
  q6[2] = 0;  // the left hinge alone must find its angle again
  const Result r6 = solve(m, p6, o, ws, q6);
  EXPECT_EQ(r6.status, Status::Converged);
  EXPECT_NEAR(q6[2], q_goal[2], 1e-6);
  EXPECT_EQ(q6[0], q_goal[0]);
}

// --- Objectives: many effectors, regularisation, locks ---------------------------------------

TEST(IkObjectives, FullBodyFiveEffectorsFromAReachablePose) {
  const Scene character = make_procedural_character();
  SkeletonModelOptions mo;
  mo.root_translates = true;
  const Model m = model_from_skeleton(character.skeleton, {}, mo);
  // Targets from a known pose, so they are reachable together.
  VectorXd truth = m.neutral;
  Random rng(5);
  for (const Joint& j : m.joints)
    if (j.type == JointType::Ball) {
      const Vector3d w(rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4));
      truth.segment<4>(j.iq) = Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized())).coeffs();
    }
  truth.segment<3>(0) = Vector3d(0.1, -0.05, 0.2);
  Workspace ws;
  forward_kinematics(m, truth, ws);
  Problem p;
  for (const char* name : {"LeftHand", "RightHand", "LeftFoot", "RightFoot", "Head"}) {
    Effector e;
    e.joint = m.find(name);
    e.target_position = ws.p[e.joint];
    e.use_orientation = std::string(name) == "Head";
    e.target_orientation = Quaterniond(ws.R[e.joint]);
    p.effectors.push_back(e);
  }
  p.regularization = 0.05;
  SolveOptions o;
  o.max_iterations = 200;
  VectorXd q = m.neutral;
  const Result r = solve(m, p, o, ws, q);
  EXPECT_EQ(r.status, Status::Converged);
  for (const EffectorError& e : r.errors) EXPECT_LT(e.position, 1e-5);
}

TEST(IkObjectives, RegularisationKeepsARedundantChainNearTheReference) {
  const Model m = planar_arm({0.3, 0.3, 0.3, 0.3, 0.3});
  const Vector3d target(0.9, 0.6, 0);
  VectorXd reference = m.neutral;
  reference << 0.2, 0.2, 0.2, 0.2, 0.2;
  double dist[2];
  for (int pass = 0; pass < 2; ++pass) {
    Problem p = reach(m, target);
    p.reference = reference;
    p.regularization = pass ? 0.2 : 0;
    SolveOptions o;
    o.max_iterations = 300;
    Workspace ws;
    VectorXd q = m.neutral;
    q << 1.2, -0.8, 0.9, -0.6, 0.4;  // start far from the reference
    const Result r = solve(m, p, o, ws, q);
    EXPECT_EQ(r.status, Status::Converged) << "pass " << pass;
    dist[pass] = (q - reference).norm();
  }
  EXPECT_LT(dist[1], 0.5 * dist[0]) << "the pull moved the solution towards the reference without losing the target";
}

TEST(IkObjectives, LockedJointsDoNotMove) {
  const Model m = planar_arm({1, 1, 1});
  Problem p = reach(m, Vector3d(1.0, 1.5, 0));
  p.locked = {1};
  for (Solver s : kIterative) {
    SolveOptions o;
    o.solver = s;
    o.max_iterations = 500;
    Workspace ws;
    VectorXd q = m.neutral;
    q[1] = 0.7;
    solve(m, p, o, ws, q);
    EXPECT_EQ(q[1], 0.7) << to_string(s);
  }
}

// --- Two-bone -------------------------------------------------------------------------------

TEST(IkTwoBone, ExactWithPoleAndFallsBackToStraightWhenTooFar) {
  const Scene character = make_procedural_character();
  const Model m = model_from_skeleton(character.skeleton);
  Workspace ws;
  forward_kinematics(m, m.neutral, ws);
  const int hand = m.find("LeftHand"), upper = m.find("LeftUpperArm"), fore = m.find("LeftForearm");
  const Vector3d shoulder = ws.p[upper];
  Problem p;
  Effector e;
  e.joint = hand;
  e.target_position = shoulder + Vector3d(0.2, -0.1, 0.3);
  e.use_orientation = true;
  e.target_orientation = Quaterniond(Eigen::AngleAxisd(0.5, Vector3d::UnitX()));
  p.effectors.push_back(e);
  SolveOptions o;
  o.solver = Solver::TwoBone;
  o.pole = shoulder + Vector3d(0, 0, -1);  // elbow backwards
  VectorXd q = m.neutral;
  Result r = solve(m, p, o, ws, q);
  EXPECT_EQ(r.status, Status::Converged);
  EXPECT_LT(r.errors[0].position, 1e-9);
  EXPECT_LT(r.errors[0].orientation, 1e-9);
  forward_kinematics(m, q, ws);
  // The elbow lies on the pole's side of the shoulder→target line.
  const Vector3d axis = (e.target_position - shoulder).normalized();
  Vector3d elbow = ws.p[fore] - shoulder, pole = o.pole - shoulder;
  elbow -= elbow.dot(axis) * axis;
  pole -= pole.dot(axis) * axis;
  EXPECT_GT(elbow.normalized().dot(pole.normalized()), 0.999);
  // Too far: the arm straightens towards the target, no NaN.
  p.effectors[0].target_position = shoulder + Vector3d(2, 0, 0);
  q = m.neutral;
  r = solve(m, p, o, ws, q);
  EXPECT_EQ(r.status, Status::Unreachable);
  EXPECT_TRUE(q.allFinite());
  forward_kinematics(m, q, ws);
  EXPECT_GT((ws.p[hand] - shoulder).normalized().dot(Vector3d::UnitX()), 1 - 1e-9);
}

// --- Degenerate input -----------------------------------------------------------------------

TEST(IkDegenerate, BadProblemsAreClearErrors) {
  const Model m = planar_arm({1, 1});
  Workspace ws;
  VectorXd q = m.neutral;
  Problem p = reach(m, Vector3d(NAN, 0, 0));
  test::expect_input_error([&] { solve(m, p, {}, ws, q); }, {"effectors[0]", "NaN or infinite"});
  p = reach(m, Vector3d(INFINITY, 0, 0));
  test::expect_input_error([&] { solve(m, p, {}, ws, q); }, {"NaN or infinite"});
  p = reach(m, Vector3d(1, 0, 0));
  p.effectors[0].joint = 17;
  test::expect_input_error([&] { solve(m, p, {}, ws, q); }, {"joint index 17"});
  p = reach(m, Vector3d(1, 0, 0));
  p.effectors[0].use_orientation = true;
  p.effectors[0].target_orientation = Quaterniond(2, 0, 0, 0);
  test::expect_input_error([&] { solve(m, p, {}, ws, q); }, {"unit quaternion"});
  // Contradictory: a joint locked at a value its limits forbid.
  const Model limited = planar_arm({1, 1}, -0.5, 0.5);
  VectorXd ql = limited.neutral;
  ql[0] = 1.0;
  p = reach(limited, Vector3d(1, 0, 0));
  p.locked = {0};
  test::expect_input_error([&] { solve(limited, p, {}, ws, ql); }, {"locked", "outside its limits"});
  p.locked = {9};
  test::expect_input_error([&] { solve(limited, p, {}, ws, ql); }, {"locked[0]", "not in the model"});
  VectorXd short_q(1);
  test::expect_input_error([&] { solve(m, reach(m, Vector3d(1, 0, 0)), {}, ws, short_q); }, {"configuration"});
}

TEST(IkDegenerate, ZeroLengthBonesAndTargetAtTheJointStayFinite) {
  // Two joints at the same place (a zero-length bone), then a normal one.
  Skeleton sk;
  sk.add_joint("root", -1, Transform());
  sk.add_joint("same", 0, Transform());
  sk.add_joint("elbow", 1, {Vec3(0, 1, 0), Quat::Identity(), Vec3::Ones()});
  sk.add_joint("hand", 2, {Vec3(0, 1, 0), Quat::Identity(), Vec3::Ones()});
  const Model m = model_from_skeleton(sk);
  for (const Vector3d target :
       {Vector3d(0, 0, 0) /* the root pivot itself */, Vector3d(0.5, 1.2, 0.1), Vector3d(0, 5, 0)}) {
    for (Solver s : {Solver::DampedLeastSquares, Solver::JacobianTranspose, Solver::GradientDescent, Solver::CCD,
                     Solver::FABRIK, Solver::TwoBone}) {
      SolveOptions o;
      o.solver = s;
      Workspace ws;
      VectorXd q = m.neutral;
      Result r;
      solve(m, reach(m, target, "hand"), o, ws, q, r);
      EXPECT_TRUE(q.allFinite()) << to_string(s);
      EXPECT_TRUE(std::isfinite(r.errors[0].position)) << to_string(s);
      if (target.norm() > 2.5) EXPECT_EQ(r.status, Status::Unreachable) << to_string(s);
    }
  }
  // Every joint locked: nothing can move; a status, not a crash.
  Problem p = reach(m, Vector3d(1, 1, 0), "hand");
  p.locked = {0, 1, 2, 3};
  Workspace ws;
  VectorXd q = m.neutral;
  const Result r = solve(m, p, {}, ws, q);
  EXPECT_NE(r.status, Status::Converged);
  EXPECT_EQ(q, m.neutral);
}

// --- Skeleton bridge ------------------------------------------------------------------------

TEST(IkSkeleton, ModelFkMatchesAnimkitFkAndPoseRoundTrips) {
  const Scene character = make_procedural_character();
  const Skeleton& sk = character.skeleton;
  // A pose from the walk clip.
  std::vector<Transform> locals = sk.rest;
  SamplingCursor cursor;
  cursor.reset(character.clips[0]);
  std::vector<std::vector<float>> weights(sk.size());
  sample_clip(character.clips[0], 0.3f, Extrapolation::Clamp, cursor, locals, weights);
  SkeletonModelOptions mo;
  mo.root_translates = true;
  const Model m = model_from_skeleton(sk, locals, mo);
  VectorXd q(m.nq);
  configuration_from_pose(m, sk, locals, q);
  Workspace ws;
  forward_kinematics(m, q, ws);
  std::vector<Mat4> lm(sk.size()), world(sk.size());
  local_matrices(locals, lm);
  local_to_model(sk.parents, lm, world);
  for (int j = 0; j < sk.size(); ++j)
    EXPECT_LT((ws.p[j] - world[j].block<3, 1>(0, 3).cast<double>()).norm(), 1e-5) << sk.names[j];
  std::vector<Transform> back = sk.rest;
  pose_from_configuration(m, sk, q, back);
  for (int j = 0; j < sk.size(); ++j) {
    EXPECT_LT(back[j].rotation.angularDistance(locals[j].rotation), 1e-5) << sk.names[j];
    EXPECT_LT((back[j].translation - locals[j].translation).norm(), 1e-5) << sk.names[j];
  }
}

// --- CLI ------------------------------------------------------------------------------------

std::string bvh_asset() { return test::shell_quote(test::shared_path("data/bvh/cmu/01_01.bvh")); }

TEST(IkCli, SolvesABvhFrameAndWritesEveryFormat) {
  test::TempDir dir;
  const test::CommandResult pose = test::run_cli("pose " + bvh_asset() + " --frame 10 --json");
  ASSERT_EQ(pose.exit_code, 0) << pose.err;
  const auto nodes = nlohmann::json::parse(pose.out)["nodes"];
  // A reachable target: the left hand's own position, nudged.
  std::vector<double> hand;
  for (const auto& n : nodes)
    if (n["name"] == "LeftHand")
      hand = {n["world"][12].get<double>(), n["world"][13].get<double>(), n["world"][14].get<double>()};
  ASSERT_EQ(hand.size(), 3u);
  const std::string target =
      "LeftHand=" + std::to_string(hand[0] + 2) + "," + std::to_string(hand[1] - 3) + "," + std::to_string(hand[2] + 1);
  for (const char* ext : {".bvh", ".glb", ".obj"}) {
    const std::string out = dir.file(std::string("posed") + ext);
    const test::CommandResult r = test::run_cli("ik " + bvh_asset() + " --frame 10 --target " + target +
                                                " --json --out " + test::shell_quote(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["status"], "converged") << r.out.substr(0, 400);
    EXPECT_LT(j["effectors"][0]["position_error"].get<double>(), 1e-3);
    EXPECT_EQ(j["joints"].size(), nodes.size());
    EXPECT_EQ(j["joints"][0]["rotation"].size(), 4u);
    EXPECT_TRUE(test::fs::exists(out)) << ext;
  }
  // The written BVH, posed again, puts the hand on the target.
  const test::CommandResult again =
      test::run_cli("pose " + test::shell_quote(dir.file("posed.bvh")) + " --frame 0 --json");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json again_json =
      nlohmann::json::parse(again.out);  // outlives the loop (a temporary's member would not)
  for (const auto& n : again_json["nodes"])
    if (n["name"] == "LeftHand") {
      EXPECT_NEAR(n["world"][12].get<double>(), hand[0] + 2, 1e-2);
      EXPECT_NEAR(n["world"][13].get<double>(), hand[1] - 3, 1e-2);
      EXPECT_NEAR(n["world"][14].get<double>(), hand[2] + 1, 1e-2);
    }
}

TEST(IkCli, BadTargetsAreReported) {
  const test::CommandResult unknown = test::run_cli("ik " + bvh_asset() + " --target Tail=1,2,3");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_TRUE(test::contains(unknown.err, "Tail")) << unknown.err;
  const test::CommandResult nan = test::run_cli("ik " + bvh_asset() + " --target LeftHand=nan,2,3");
  EXPECT_EQ(nan.exit_code, 1);
  EXPECT_TRUE(test::contains(nan.err, "finite")) << nan.err;
  const test::CommandResult few = test::run_cli("ik " + bvh_asset() + " --target LeftHand=1,2");
  EXPECT_EQ(few.exit_code, 1);
  EXPECT_TRUE(test::contains(few.err, "expected 3 numbers")) << few.err;
  const test::CommandResult junk = test::run_cli("ik " + bvh_asset() + " --target LeftHand=1,x,3");
  EXPECT_EQ(junk.exit_code, 1);
  EXPECT_EQ(test::run_cli("ik " + bvh_asset()).exit_code, 2) << "--target is required";
  EXPECT_EQ(test::run_cli("ik " + bvh_asset() + " --target LeftHand=1,2,3 --solver magic").exit_code, 2);
  const test::CommandResult lock = test::run_cli("ik " + bvh_asset() + " --target LeftHand=1,2,3 --lock Nope");
  EXPECT_EQ(lock.exit_code, 1);
  EXPECT_TRUE(test::contains(lock.err, "Nope")) << lock.err;
}

}  // namespace
}  // namespace animkit::ik
