#pragma once
// Shared helpers for the curves tests.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <random>
#include <string>

#include "animkit/core/error.h"

namespace animkit::curves::test {

/// Strictly increasing random knots with spacings in [lo, hi].
inline Eigen::VectorXd random_knots(int n, std::mt19937& rng, double lo = 0.2, double hi = 1.5) {
  std::uniform_real_distribution<double> gap(lo, hi);
  Eigen::VectorXd t(n);
  t[0] = -1.0;
  for (int i = 1; i < n; ++i) t[i] = t[i - 1] + gap(rng);
  return t;
}

/// Runs f, expects an animkit::InputError whose what() contains every fragment.
inline void expect_input_error(const std::function<void()>& f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const animkit::InputError& e) {
    const std::string msg = e.what();
    for (const auto& frag : fragments) EXPECT_NE(msg.find(frag), std::string::npos) << "message: " << msg;
  }
}

}  // namespace animkit::curves::test
