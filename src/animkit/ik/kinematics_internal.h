#pragma once
// Internal to the ik module: the FK's fast sin/cos and the restarts' random configurations.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "animkit/ik/kinematics.h"

namespace animkit::ik {

/// sin and cos of x together, for the FK's hot loop: Cody–Waite reduction to [−π/4, π/4] and
/// fdlibm's minimax kernels (within 2 ulp of std::sin/std::cos), std::sin/std::cos beyond
/// |x| = 1e5 and for non-finite x. Several times cheaper than the libm call.
inline void sincos_fast(double x, double& s, double& c) {
  if (!(std::abs(x) < 1e5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  // k = round(x·2/π) by the 1.5·2⁵² trick (exact for |k| < 2⁵¹).
  constexpr double two_over_pi = 6.36619772367581382433e-01, shifter = 6755399441055744.0;
  const double kd = (x * two_over_pi + shifter) - shifter;
  const int k = static_cast<int>(kd);
  // π/2 in three parts of 33 bits (fdlibm's pio2_1, pio2_2, pio2_2t): k·part is exact.
  const double r =
      ((x - kd * 1.57079632673412561417e+00) - kd * 6.07710050630396597660e-11) - kd * 2.02226624879595063154e-21;
  const double z = r * r;
  const double sr = r + r * z *
                            (-1.66666666666666324348e-01 +
                             z * (8.33333333332248946124e-03 +
                                  z * (-1.98412698298579493134e-04 +
                                       z * (2.75573137070700676789e-06 +
                                            z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
  const double cr = 1 - 0.5 * z +
                    z * z *
                        (4.16666666666666019037e-02 +
                         z * (-1.38888888888741095749e-03 +
                              z * (2.48015872894767294178e-05 +
                                   z * (-2.75573143513906633035e-07 +
                                        z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  switch (k & 3) {
    case 0:
      s = sr;
      c = cr;
      break;
    case 1:
      s = cr;
      c = -sr;
      break;
    case 2:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}

/// Small deterministic generator (splitmix64) for restarts; identical on every platform.
struct Random {
  std::uint64_t state;
  explicit Random(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return (next() >> 11) * (1.0 / 9007199254740992.0); }  ///< [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
};

/// A random configuration inside the limits (infinite ranges: [−π, π] for angles, the start
/// value for translations), leaving `locked` joints (per tangent coordinate) at `q_keep`.
void random_configuration(const Model& model, Random& rng, const Eigen::Ref<const Eigen::VectorXd>& q_keep,
                          const std::vector<unsigned char>& locked_dofs, Eigen::Ref<Eigen::VectorXd> out);

}  // namespace animkit::ik
