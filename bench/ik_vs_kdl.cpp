// ik_vs_kdl: animkit's IK solvers and Orocos KDL's, side by side, on the chains and targets of
// ../shared/bench/ik (README there: formats and protocol). TRAC-IK's protocol: 5 ms per solve,
// success = position error < 1e-5 m, rotation error < 1e-4 rad and every joint inside its
// limits, checked by an FK written here from chains.json (neither library's own), failures
// timed in full.
//
//   ik_vs_kdl [--json] [--data DIR] [--solutions OUT] [--limit N] [--solvers a,b,...]
//             [--chains a,b] [--budget-us 5000] [--baseline-limit 200]
//
// Solvers: animkit dls (restarts inside the budget), jt, gd, ccd, fabrik (the baselines, on the
// first --baseline-limit targets per chain: they rarely converge to 1e-5, so each costs the
// whole budget); KDL lma (ChainIkSolverPos_LMA, unit weights), lma_rr (LMA with random
// restarts inside the budget) and nr_jl (ChainIkSolverPos_NR_JL, called again from its own
// answer until success or the budget; 6-D only, it has no position-only mode).
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "animkit/ik/limits.h"
#include "animkit/io/ik_chains.h"
#include "animkit/ik/model.h"
#include "animkit/ik/kinematics_internal.h"
#include "animkit/ik/solve.h"

namespace fs = std::filesystem;
using animkit::ik::ChainDescription;
using Clock = std::chrono::steady_clock;

namespace {

struct Target {
  int idx = 0;
  std::vector<double> q_gen, seed;
  Eigen::Vector3d p;
  Eigen::Quaterniond r;
};

std::vector<Target> load_targets(const std::string& path, int dof) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<Target> out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> v;
    const char* s = line.c_str();
    char* end = nullptr;
    while (*s) {
      v.push_back(std::strtod(s, &end));
      s = end;
      if (*s == ',')
        ++s;
      else if (*s)
        break;
    }
    if (static_cast<int>(v.size()) != 1 + dof + 7 + dof) throw std::runtime_error(path + ": bad row: " + line);
    Target t;
    t.idx = static_cast<int>(v[0]);
    t.q_gen.assign(v.begin() + 1, v.begin() + 1 + dof);
    t.p = {v[1 + dof], v[2 + dof], v[3 + dof]};
    t.r = Eigen::Quaterniond(v[7 + dof], v[4 + dof], v[5 + dof], v[6 + dof]).normalized();
    t.seed.assign(v.begin() + 8 + dof, v.end());
    out.push_back(std::move(t));
  }
  return out;
}

/// The independent check: URDF FK straight from the description.
Eigen::Isometry3d reference_fk(const ChainDescription& c, const double* q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (size_t i = 0; i < c.joints.size(); ++i) {
    const auto& j = c.joints[i];
    T.translate(j.origin_xyz);
    T.rotate(j.origin_rotation);
    if (j.prismatic)
      T.translate(j.axis * q[i]);
    else
      T.rotate(Eigen::AngleAxisd(q[i], j.axis));
  }
  T.translate(c.tip_xyz);
  T.rotate(c.tip_rotation);
  return T;
}

bool check(const ChainDescription& c, const Target& t, const double* q, bool six_d) {
  for (size_t i = 0; i < c.joints.size(); ++i)
    if (!std::isfinite(q[i]) || q[i] < c.joints[i].lower || q[i] > c.joints[i].upper) return false;
  const Eigen::Isometry3d T = reference_fk(c, q);
  if (!((T.translation() - t.p).norm() < 1e-5)) return false;
  if (!six_d) return true;
  const Eigen::Quaterniond r(T.rotation());
  return 2 * std::asin(std::min(1.0, (r.conjugate() * t.r).vec().norm())) < 1e-4;
}

KDL::Chain kdl_chain(const ChainDescription& c) {
  auto frame = [](const Eigen::Vector3d& p, const Eigen::Quaterniond& r) {
    return KDL::Frame(KDL::Rotation::Quaternion(r.x(), r.y(), r.z(), r.w()), KDL::Vector(p.x(), p.y(), p.z()));
  };
  KDL::Chain chain;
  // URDF's Trans·Rot(origin_i)·Motion_i: KDL segments are Motion·f_tip, so the first origin is
  // a fixed segment and each joint's f_tip is the next joint's origin (the last one's the tip).
  chain.addSegment(
      KDL::Segment("base", KDL::Joint(KDL::Joint::None), frame(c.joints[0].origin_xyz, c.joints[0].origin_rotation)));
  for (size_t i = 0; i < c.joints.size(); ++i) {
    const auto& j = c.joints[i];
    const KDL::Joint joint(j.name, KDL::Vector(0, 0, 0), KDL::Vector(j.axis.x(), j.axis.y(), j.axis.z()),
                           j.prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
    const KDL::Frame next = i + 1 < c.joints.size() ? frame(c.joints[i + 1].origin_xyz, c.joints[i + 1].origin_rotation)
                                                    : frame(c.tip_xyz, c.tip_rotation);
    chain.addSegment(KDL::Segment(j.name, joint, next));
  }
  return chain;
}

struct Row {
  std::string chain, solver, library, task, seed_mode;
  int targets = 0, successes = 0;
  double median_us = 0, p99_us = 0, mean_us = 0, mean_iterations = -1, mean_restarts = -1;
  double success_rate() const { return targets ? double(successes) / targets : 0; }
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * v.size())) - (p > 0 ? 1 : 0));
  return v[k];
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ','))
    if (!x.empty()) out.push_back(x);
  return out;
}

/// One solver under test: solve(target, seed, q_out) → iterations (or -1 if unknown).
using SolveFn = std::function<int(const Target&, const std::vector<double>& seed, std::vector<double>& q)>;

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  const bool verbose = std::getenv("IK_VS_KDL_VERBOSE") != nullptr;  // failures to stderr
  std::string data = std::string(ANIMKIT_BENCH_SHARED_DIR) + "/bench/ik", solutions;
  int limit = 0, baseline_limit = 200;
  double budget_us = 5000;
  int dls_iterations = 30;  // per attempt before a restart (tuning knob)
  double dls_damping = 1e-1;
  std::vector<std::string> solvers = {"dls", "jt", "gd", "ccd", "fabrik", "lma", "lma_rr", "nr_jl"}, chains_wanted;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "ik_vs_kdl: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--json")
      json = true;
    else if (a == "--data")
      data = value();
    else if (a == "--solutions")
      solutions = value();
    else if (a == "--limit")
      limit = std::atoi(value().c_str());
    else if (a == "--baseline-limit")
      baseline_limit = std::atoi(value().c_str());
    else if (a == "--budget-us")
      budget_us = std::atof(value().c_str());
    else if (a == "--dls-iterations")
      dls_iterations = std::atoi(value().c_str());
    else if (a == "--dls-damping")
      dls_damping = std::atof(value().c_str());
    else if (a == "--solvers")
      solvers = split(value());
    else if (a == "--chains")
      chains_wanted = split(value());
    else if (a == "--help" || a == "-h") {
      std::printf(
          "usage: ik_vs_kdl [--json] [--data DIR] [--solutions OUT] [--limit N] [--solvers "
          "dls,jt,gd,ccd,fabrik,lma,lma_rr,nr_jl]\n"
          "                 [--chains a,b] [--budget-us 5000] [--baseline-limit 200]\n");
      return 0;
    } else {
      std::fprintf(stderr, "ik_vs_kdl: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::vector<ChainDescription> chains;
  try {
    chains = animkit::load_ik_chains(data + "/chains.json");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ik_vs_kdl: %s\n", e.what());
    return 1;
  }
  if (!solutions.empty()) fs::create_directories(solutions);
  const auto t_start = Clock::now();
  std::vector<Row> rows;
  double restarts_sum = 0;  // animkit's restarts, per row

  for (const ChainDescription& c : chains) {
    if (!chains_wanted.empty() && std::find(chains_wanted.begin(), chains_wanted.end(), c.name) == chains_wanted.end())
      continue;
    const int dof = static_cast<int>(c.joints.size());
    std::vector<Target> targets = load_targets(data + "/" + c.targets_file, dof);
    if (limit > 0 && static_cast<int>(targets.size()) > limit) targets.resize(limit);
    std::vector<double> seed_mid = c.seed_mid.empty() ? std::vector<double>(dof, 0.0) : c.seed_mid;

    // animkit set-up: the model, one effector at the tip, a reused workspace.
    const animkit::ik::Model model = animkit::ik::model_from_chain(c);
    animkit::ik::Problem problem;
    problem.effectors.resize(1);
    problem.effectors[0].joint = model.find("tip");
    animkit::ik::Workspace ws;
    animkit::ik::Result result;
    Eigen::VectorXd q(model.nq);

    // KDL set-up.
    const KDL::Chain kchain = kdl_chain(c);
    KDL::JntArray qmin(dof), qmax(dof), kin(dof), kout(dof);
    for (int i = 0; i < dof; ++i) {
      qmin(i) = c.joints[i].lower;
      qmax(i) = c.joints[i].upper;
    }
    Eigen::Matrix<double, 6, 1> L6 = Eigen::Matrix<double, 6, 1>::Ones(), L3 = L6;
    L3.tail<3>().setZero();
    KDL::ChainIkSolverPos_LMA lma6(kchain, L6), lma3(kchain, L3);
    KDL::ChainFkSolverPos_recursive kfk(kchain);
    KDL::ChainIkSolverVel_pinv kvel(kchain);
    KDL::ChainIkSolverPos_NR_JL nrjl(kchain, qmin, qmax, kfk, kvel, 100, 1e-5);

    for (const bool six_d : {true, false}) {
      for (const std::string& seed_mode : {std::string("mid"), std::string("random")}) {
        for (const std::string& name : solvers) {
          const bool kdl = name == "lma" || name == "lma_rr" || name == "nr_jl";
          if (name == "nr_jl" && !six_d) continue;
          SolveFn fn;
          int n_targets = static_cast<int>(targets.size());
          if (!kdl) {
            animkit::ik::SolveOptions o;
            if (!animkit::ik::parse_solver(name, o.solver) || o.solver == animkit::ik::Solver::TwoBone) {
              std::fprintf(stderr, "ik_vs_kdl: unknown solver %s\n", name.c_str());
              return 2;
            }
            // Converge a little inside the protocol's tolerances, so the independent check
            // never sees an answer on the edge.
            o.position_tolerance = 0.5e-5;
            o.orientation_tolerance = 0.5e-4;
            o.time_budget_us = budget_us;
            o.max_restarts = 1 << 20;
            o.max_iterations = o.solver == animkit::ik::Solver::DampedLeastSquares ? dls_iterations : 500;
            o.initial_damping = dls_damping;
            if (o.solver != animkit::ik::Solver::DampedLeastSquares && baseline_limit > 0)
              n_targets = std::min(n_targets, baseline_limit);
            fn = [&, o, six_d](const Target& t, const std::vector<double>& seed, std::vector<double>& out) {
              animkit::ik::Effector& e = problem.effectors[0];
              e.target_position = t.p;
              e.use_orientation = six_d;
              e.target_orientation = t.r;
              animkit::ik::SolveOptions oo = o;
              oo.seed = 0x5EED0000u + t.idx;
              for (int i = 0; i < dof; ++i) q[i] = seed[i];
              animkit::ik::solve(model, problem, oo, ws, q, result);
              out.assign(q.data(), q.data() + dof);
              restarts_sum += result.restarts;
              return result.iterations;
            };
          } else {
            const KDL::Frame goal(KDL::Rotation::Quaternion(0, 0, 0, 1), KDL::Vector(0, 0, 0));
            fn = [&, name, six_d](const Target& t, const std::vector<double>& seed, std::vector<double>& out) {
              const KDL::Frame goal(KDL::Rotation::Quaternion(t.r.x(), t.r.y(), t.r.z(), t.r.w()),
                                    KDL::Vector(t.p.x(), t.p.y(), t.p.z()));
              for (int i = 0; i < dof; ++i) kin(i) = seed[i];
              const auto t0 = Clock::now();
              auto elapsed = [&] { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); };
              int iterations = 0;
              animkit::ik::Random rng(0x5EED0000u + t.idx);
              KDL::ChainIkSolverPos_LMA& lma = six_d ? lma6 : lma3;
              while (true) {
                if (name == "nr_jl") {
                  nrjl.CartToJnt(kin, goal, kout);
                  iterations = -1;
                } else {
                  lma.CartToJnt(kin, goal, kout);
                  iterations += lma.lastNrOfIter;
                }
                out.assign(kout.data.data(), kout.data.data() + dof);
                if (name == "lma" || check(c, t, out.data(), six_d) || elapsed() >= budget_us) break;
                if (name == "lma_rr") {
                  for (int i = 0; i < dof; ++i) {
                    const double lo = std::isfinite(qmin(i)) ? qmin(i) : -M_PI,
                                 hi = std::isfinite(qmax(i)) ? qmax(i) : M_PI;
                    kin(i) = rng.uniform(lo, hi);
                  }
                } else {
                  kin = kout;  // NR_JL: carry on from where it stopped
                }
              }
              return iterations;
            };
          }
          Row row{c.name, name, kdl ? "kdl" : "animkit", six_d ? "6D" : "3D", seed_mode};
          std::vector<double> times;
          times.reserve(n_targets);
          double iter_sum = 0;
          restarts_sum = 0;
          bool iter_known = true;
          std::vector<double> answer;
          std::ofstream csv;
          if (!solutions.empty()) {
            csv.open(solutions + "/" + row.library + "_" + name + "_" + c.name + "_" + row.task + "_" + seed_mode +
                     ".csv");
            csv << "idx";
            for (int i = 0; i < dof; ++i) csv << ",q" << i;
            csv << "\n";
            csv.precision(17);
          }
          for (int k = 0; k < n_targets; ++k) {
            const Target& t = targets[k];
            const std::vector<double>& seed = seed_mode == "mid" ? seed_mid : t.seed;
            const auto t0 = Clock::now();
            const int it = fn(t, seed, answer);
            times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
            if (it < 0) iter_known = false;
            iter_sum += it;
            const bool ok = check(c, t, answer.data(), six_d);
            row.successes += ok;
            if (!ok && verbose)
              std::fprintf(stderr, "fail: %s %s %s %s target %d (%.0f us)%s\n", c.name.c_str(), name.c_str(),
                           row.task.c_str(), seed_mode.c_str(), t.idx, times.back(),
                           kdl ? ""
                               : (std::string(" status ") + animkit::ik::to_string(result.status) + " pos " +
                                  std::to_string(result.errors[0].position) + " rot " +
                                  std::to_string(result.errors[0].orientation))
                                     .c_str());
            if (csv.is_open()) {
              csv << t.idx;
              for (double v : answer) csv << "," << v;
              csv << "\n";
            }
          }
          row.targets = n_targets;
          row.median_us = percentile(times, 0.5);
          row.p99_us = percentile(times, 0.99);
          double sum = 0;
          for (double x : times) sum += x;
          row.mean_us = times.empty() ? 0 : sum / times.size();
          row.mean_iterations = iter_known && n_targets ? iter_sum / n_targets : -1;
          row.mean_restarts = kdl || !n_targets ? -1 : restarts_sum / n_targets;
          if (json) {
            nlohmann::ordered_json j = {{"chain", row.chain},
                                        {"solver", row.solver},
                                        {"library", row.library},
                                        {"task", row.task},
                                        {"seed_mode", row.seed_mode},
                                        {"targets", row.targets},
                                        {"success_rate", row.success_rate()},
                                        {"median_us", row.median_us},
                                        {"p99_us", row.p99_us},
                                        {"mean_us", row.mean_us}};
            j["mean_iterations"] = row.mean_iterations >= 0 ? nlohmann::ordered_json(row.mean_iterations)
                                                            : nlohmann::ordered_json(nullptr);
            if (row.mean_restarts >= 0) j["mean_restarts"] = row.mean_restarts;
            std::printf("%s\n", j.dump().c_str());
          } else {
            char iters[32] = "n/a", restarts[32] = "";
            if (row.mean_iterations >= 0) std::snprintf(iters, sizeof iters, "%.1f", row.mean_iterations);
            if (row.mean_restarts >= 0) std::snprintf(restarts, sizeof restarts, "  restarts %.2f", row.mean_restarts);
            std::printf("%-13s %-8s %-7s %-3s %-6s %5d  success %6.2f%%  median %8.1f us  p99 %8.1f us  iters %s%s\n",
                        row.chain.c_str(), row.solver.c_str(), row.library.c_str(), row.task.c_str(),
                        row.seed_mode.c_str(), row.targets, 100 * row.success_rate(), row.median_us, row.p99_us, iters,
                        restarts);
          }
          std::fflush(stdout);
          rows.push_back(row);
        }
      }
    }
  }
  const double total_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  std::fprintf(stderr, "ik_vs_kdl: %zu rows in %.1f s\n", rows.size(), total_s);
  return 0;
}
