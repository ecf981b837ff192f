#include "animkit/curves/knots.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "animkit/core/error.h"

namespace animkit::curves {

namespace detail {
void fail(const std::string& where, const std::string& problem) { throw InputError("", where, problem); }
}  // namespace detail

namespace {
std::string num(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}
}  // namespace

void validate_knots(std::span<const double> knots, std::size_t min_count, const std::string& what) {
  if (knots.size() < min_count)
    detail::fail("knots",
                 what + " needs at least " + std::to_string(min_count) + " keys, got " + std::to_string(knots.size()));
  // Fast scan first; the messages are only built for the offending knot.
  for (std::size_t i = 0; i < knots.size(); ++i) {
    if (std::isfinite(knots[i]) && (i == 0 || knots[i] > knots[i - 1])) continue;
    const std::string where = "knot " + std::to_string(i);
    if (!std::isfinite(knots[i])) detail::fail(where, "time " + num(knots[i]) + " is not finite");
    detail::fail(where, "time " + num(knots[i]) + " is not greater than knot " + std::to_string(i - 1) + " (" +
                            num(knots[i - 1]) + "): knots must be strictly increasing");
  }
}

void validate_values(const Eigen::MatrixXd& values, Eigen::Index rows, const std::string& name) {
  if (values.rows() != rows)
    detail::fail(
        name, std::to_string(values.rows()) + " rows for " + std::to_string(rows) + " knots (need one row per knot)");
  if (values.cols() < 1) detail::fail(name, "no columns (dimension must be at least 1)");
  if (!values.allFinite()) {
    for (Eigen::Index i = 0; i < values.rows(); ++i)
      if (!values.row(i).allFinite()) detail::fail(name, "row " + std::to_string(i) + " is not finite");
  }
}

Eigen::Index find_segment(std::span<const double> knots, double t) {
  const auto n = static_cast<Eigen::Index>(knots.size());
  // First knot strictly greater than t, minus one; clamp to a valid segment.
  const auto it = std::upper_bound(knots.begin(), knots.end(), t);
  const Eigen::Index i = static_cast<Eigen::Index>(it - knots.begin()) - 1;
  return std::clamp<Eigen::Index>(i, 0, n - 2);
}

}  // namespace animkit::curves
