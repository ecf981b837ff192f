#pragma once
// Knot vectors: validation of user input and segment search (binary, or a forward cursor for
// sorted sample times). Every curve in this module stores its knots as a strictly increasing,
// finite Eigen::VectorXd and its values as a matrix with one row per knot.
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>

namespace animkit::curves {

/// What a curve returns for t outside [t_front, t_back].
enum class Extrapolation {
  Clamp,   ///< hold the end value; derivatives are zero outside the range
  Linear,  ///< continue along the end tangent; second derivative is zero outside the range
};

namespace detail {
/// Throws animkit::InputError with file "" (curves are in-memory data).
[[noreturn]] void fail(const std::string& where, const std::string& problem);
/// Throws unless the sample time is finite (a NaN time would otherwise yield a NaN value).
inline void check_time(double t) {
  if (!(t - t == 0.0)) fail("t", "sample time " + std::to_string(t) + " is not finite");
}
}  // namespace detail

/// Throws InputError unless `knots` has at least `min_count` entries, all finite and strictly
/// increasing. `what` names the curve kind in the message ("natural cubic spline").
void validate_knots(std::span<const double> knots, std::size_t min_count, const std::string& what);

/// Throws InputError unless `values` has one row per knot (`rows`), at least one column and only
/// finite entries. `name` is used as the `where` of the error ("values", "tangents").
void validate_values(const Eigen::MatrixXd& values, Eigen::Index rows, const std::string& name);

/// Segment i with knots[i] <= t < knots[i+1], clamped to [0, n-2] (t before the first knot gives
/// 0, t at or after the last knot gives n-2). Needs n >= 2. Binary search, O(log n).
Eigen::Index find_segment(std::span<const double> knots, double t);

/// As find_segment, but starts from the segment `hint` found for the previous sample: a few
/// linear steps forward first (O(1) amortised for sorted samples), binary search otherwise.
inline Eigen::Index find_segment(std::span<const double> knots, double t, Eigen::Index hint) {
  const Eigen::Index last = static_cast<Eigen::Index>(knots.size()) - 2;
  if (hint < 0 || hint > last || t < knots[hint]) return find_segment(knots, t);
  // Short walk: dense sorted samples usually stay in the segment or move to the next one.
  for (int step = 0; step < 4; ++step) {
    if (hint == last || t < knots[hint + 1]) return hint;
    ++hint;
  }
  return hint + find_segment(knots.subspan(hint), t);
}

}  // namespace animkit::curves
