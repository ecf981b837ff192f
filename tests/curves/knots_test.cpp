#include "animkit/curves/knots.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

#include "test_util.h"

namespace animkit::curves {
namespace {

TEST(Knots, ValidateAcceptsIncreasing) {
  const std::vector<double> t{0, 0.5, 2, 7};
  EXPECT_NO_THROW(validate_knots(t, 2, "test"));
}

TEST(Knots, ValidateRejectsNonIncreasingWithKnotIndex) {
  const std::vector<double> t{0, 1, 1, 2};
  EXPECT_THROW(validate_knots(t, 2, "test"), InputError);
  test::expect_input_error([&] { validate_knots(t, 2, "test"); }, {"knot 2", "strictly increasing"});
  const std::vector<double> dec{0, 1, 0.5};
  test::expect_input_error([&] { validate_knots(dec, 2, "test"); }, {"knot 2", "not greater"});
}

TEST(Knots, ValidateRejectsNonFinite) {
  const std::vector<double> t{0, std::numeric_limits<double>::quiet_NaN(), 2};
  test::expect_input_error([&] { validate_knots(t, 2, "test"); }, {"knot 1", "not finite"});
  const std::vector<double> inf{0, 1, std::numeric_limits<double>::infinity()};
  test::expect_input_error([&] { validate_knots(inf, 2, "test"); }, {"knot 2", "not finite"});
}

TEST(Knots, ValidateRejectsTooFew) {
  const std::vector<double> t{0};
  test::expect_input_error([&] { validate_knots(t, 2, "a natural cubic spline"); },
                           {"knots", "natural cubic spline", "at least 2", "got 1"});
}

TEST(Knots, ValidateValuesRowsAndFinite) {
  Eigen::MatrixXd v(3, 2);
  v.setOnes();
  test::expect_input_error([&] { validate_values(v, 4, "values"); }, {"values", "3 rows for 4 knots"});
  v(1, 1) = std::numeric_limits<double>::infinity();
  test::expect_input_error([&] { validate_values(v, 3, "values"); }, {"values", "row 1", "not finite"});
}

TEST(Knots, FindSegmentClampsAndMatchesDefinition) {
  const std::vector<double> t{0, 1, 3, 4};
  EXPECT_EQ(find_segment(t, -5.0), 0);
  EXPECT_EQ(find_segment(t, 0.0), 0);
  EXPECT_EQ(find_segment(t, 0.999), 0);
  EXPECT_EQ(find_segment(t, 1.0), 1);
  EXPECT_EQ(find_segment(t, 2.5), 1);
  EXPECT_EQ(find_segment(t, 3.0), 2);
  EXPECT_EQ(find_segment(t, 4.0), 2);
  EXPECT_EQ(find_segment(t, 9.0), 2);
}

TEST(Knots, HintedSearchAgreesWithBinarySearch) {
  std::mt19937 rng(7);
  const Eigen::VectorXd k = test::random_knots(200, rng);
  const std::span<const double> knots(k.data(), static_cast<std::size_t>(k.size()));
  std::uniform_real_distribution<double> u(k[0] - 1, k[k.size() - 1] + 1);
  Eigen::Index hint = 0;
  for (int i = 0; i < 2000; ++i) {
    const double x = u(rng);
    hint = find_segment(knots, x, hint);
    ASSERT_EQ(hint, find_segment(knots, x)) << x;
  }
  // Sorted sweep, including long jumps past the short linear walk.
  hint = 0;
  for (double x = k[0] - 0.5; x < k[k.size() - 1] + 0.5; x += 0.37) {
    hint = find_segment(knots, x, hint);
    ASSERT_EQ(hint, find_segment(knots, x)) << x;
  }
  hint = 0;
  for (double x = k[0]; x < k[k.size() - 1]; x += 7.3) {
    hint = find_segment(knots, x, hint);
    ASSERT_EQ(hint, find_segment(knots, x)) << x;
  }
}

}  // namespace
}  // namespace animkit::curves
