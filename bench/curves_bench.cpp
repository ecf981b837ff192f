// Natural cubic spline over 1M non-uniform knots: build cost per knot, and evaluation cost per
// sample for sorted (forward cursor) and random (binary search) sample times.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "animkit/curves/cubic_spline.h"
#include "animkit/curves/quaternion_spline.h"

namespace {

using namespace animkit::curves;

constexpr int kKnots = 1 << 20;

struct Data {
  Eigen::VectorXd t;
  Eigen::MatrixXd y;
  std::vector<double> sorted, random;
};

const Data& data() {
  static const Data d = [] {
    Data d;
    std::mt19937_64 rng(1234);
    std::uniform_real_distribution<double> gap(0.5e-3, 1.5e-3), val(-1, 1);
    d.t.resize(kKnots);
    d.y.resize(kKnots, 1);
    d.t[0] = 0;
    for (int i = 1; i < kKnots; ++i) d.t[i] = d.t[i - 1] + gap(rng);
    for (int i = 0; i < kKnots; ++i) d.y(i, 0) = val(rng);
    std::uniform_real_distribution<double> ut(d.t[0], d.t[kKnots - 1]);
    d.random.resize(kKnots);
    for (double& x : d.random) x = ut(rng);
    d.sorted = d.random;
    std::sort(d.sorted.begin(), d.sorted.end());
    return d;
  }();
  return d;
}

void BM_NaturalSplineSlopes(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    Eigen::MatrixXd m = natural_spline_slopes(d.t, d.y);
    benchmark::DoNotOptimize(m.data());
  }
  state.SetItemsProcessed(state.iterations() * kKnots);
}
BENCHMARK(BM_NaturalSplineSlopes)->Unit(benchmark::kMillisecond);

// The solve alone with caller-owned output and scratch: no allocation or page faults after the
// first iteration, so this is the arithmetic cost per knot.
void BM_NaturalSplineSlopesReuse(benchmark::State& state) {
  const Data& d = data();
  Eigen::MatrixXd m;
  SplineWorkspace ws;
  for (auto _ : state) {
    natural_spline_slopes(d.t, d.y, m, ws);
    benchmark::DoNotOptimize(m.data());
  }
  state.SetItemsProcessed(state.iterations() * kKnots);
}
BENCHMARK(BM_NaturalSplineSlopesReuse)->Unit(benchmark::kMillisecond);

void BM_NaturalSplineBuild(benchmark::State& state) {
  const Data& d = data();
  for (auto _ : state) {
    HermiteSpline s = natural_cubic_spline(d.t, d.y);
    benchmark::DoNotOptimize(s.out_tangents().data());
  }
  state.SetItemsProcessed(state.iterations() * kKnots);
}
BENCHMARK(BM_NaturalSplineBuild)->Unit(benchmark::kMillisecond);

void BM_NaturalSplineEvalSorted(benchmark::State& state) {
  const Data& d = data();
  const HermiteSpline s = natural_cubic_spline(d.t, d.y);
  Eigen::MatrixXd out;
  for (auto _ : state) {
    s.evaluate(d.sorted, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kKnots);
}
BENCHMARK(BM_NaturalSplineEvalSorted)->Unit(benchmark::kMillisecond);

void BM_NaturalSplineEvalRandom(benchmark::State& state) {
  const Data& d = data();
  const HermiteSpline s = natural_cubic_spline(d.t, d.y);
  Eigen::MatrixXd out;
  for (auto _ : state) {
    s.evaluate(d.random, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kKnots);
}
BENCHMARK(BM_NaturalSplineEvalRandom)->Unit(benchmark::kMillisecond);

void BM_QuaternionSplineEvalSorted(benchmark::State& state) {
  // A 1000-key rotation track sampled at 1M sorted times.
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0, 0.3);
  const int n = 1000;
  Eigen::VectorXd t(n);
  std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity()};
  for (int i = 0; i < n; ++i) t[i] = i * 0.04 + 0.01 * std::abs(g(rng));
  for (int i = 1; i < n; ++i) q.push_back(q.back() * quat_exp(Eigen::Vector3d(g(rng), g(rng), g(rng))));
  const QuaternionSpline s(t, q);
  std::vector<double> xs(kKnots);
  for (int k = 0; k < kKnots; ++k) xs[k] = t[0] + (t[n - 1] - t[0]) * k / kKnots;
  std::vector<Eigen::Quaterniond> out;
  for (auto _ : state) {
    s.evaluate(xs, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kKnots);
}
BENCHMARK(BM_QuaternionSplineEvalSorted)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
