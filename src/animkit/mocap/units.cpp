#include "animkit/mocap/units.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "animkit/core/error.h"

namespace animkit::mocap {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Per frame (at most 600, evenly spaced) the extent of the markers seen along each axis, for
// frames that see at least `min_seen` of them.
std::vector<Eigen::Vector3d> cloud_extents(const MarkerTrajectories& m, double min_seen_fraction) {
  std::vector<Eigen::Vector3d> out;
  const int nf = m.frame_count(), nm = m.marker_count();
  const int step = std::max(1, nf / 600);
  const int need = std::max(3, static_cast<int>(std::ceil(min_seen_fraction * nm)));
  for (int f = 0; f < nf; f += step) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
    int seen = 0;
    for (int k = 0; k < nm; ++k)
      if (m.valid(f, k) && m.at(f, k).allFinite()) lo = lo.cwiseMin(m.at(f, k)), hi = hi.cwiseMax(m.at(f, k)), ++seen;
    if (seen >= need) out.push_back(hi - lo);
  }
  return out;
}

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

}  // namespace

char estimate_up_axis(const MarkerTrajectories& m) {
  if (m.up_axis) return m.up_axis;
  std::vector<double> y, z;
  for (const Eigen::Vector3d& e : cloud_extents(m, 0.5)) y.push_back(e.y()), z.push_back(e.z());
  return median(z) > median(y) ? 'z' : 'y';
}

double skeleton_height(const Skeleton& sk) {
  double lo = INFINITY, hi = -INFINITY;
  for (const Mat4& w : rest_model_matrices(sk)) lo = std::min(lo, double(w(1, 3))), hi = std::max(hi, double(w(1, 3)));
  return sk.size() ? hi - lo : 0.0;
}

double estimate_metres_per_unit(const Skeleton& sk, const MarkerTrajectories& m, char up) {
  const double height = skeleton_height(sk);
  std::vector<double> tall;
  for (const Eigen::Vector3d& e : cloud_extents(m, 0.8)) tall.push_back(up == 'z' ? e.z() : e.y());
  if (tall.empty())
    for (const Eigen::Vector3d& e : cloud_extents(m, 0)) tall.push_back(up == 'z' ? e.z() : e.y());
  const double h = median(tall);
  if (!(height > 0) || !(h > 0) || !std::isfinite(h / height)) return 0;
  const double estimate = h / height;
  for (double unit : {1.0, 0.01, 0.001, 0.0254})
    if (std::abs(estimate / unit - 1) < 0.10) return unit;
  return estimate;
}

MarkerFrame resolve_marker_frame(const Skeleton& sk, const MarkerTrajectories& m, double given_mpu,
                                 double declared_mpu, char given_up, const std::string& file) {
  MarkerFrame f;
  if (given_up) {
    f.up = given_up, f.up_from = "given";
  } else if (m.up_axis) {
    f.up = m.up_axis, f.up_from = "the marker file";
  } else {
    f.up = estimate_up_axis(m), f.up_from = "estimated";
    warn(file + ": the markers' up axis is not given and the file does not say: " + std::string(1, f.up) +
         ", along which the markers stand tallest (--marker-up to set it)");
  }
  const double estimate = estimate_metres_per_unit(sk, m, f.up);
  const double chosen = given_mpu > 0 ? given_mpu : declared_mpu;
  if (chosen > 0) {
    f.metres_per_unit = chosen;
    f.units_from = given_mpu > 0 ? "given" : "the skeleton's file";
    if (estimate > 0 && std::abs(chosen / estimate - 1) > 0.2)
      warn(file + ": the skeleton's unit (" + format("%g", chosen) + " m, " + f.units_from +
           ") disagrees with the markers' height, which suggests " + format("%.4g", estimate) +
           " m per unit; check --skeleton-units");
  } else if (estimate > 0) {
    f.metres_per_unit = estimate;
    f.units_from = "estimated";
    warn(file + ": the skeleton's unit is not given: " + format("%.4g", estimate) +
         " m per unit, from the markers' height against the skeleton's (" + format("%.3g", skeleton_height(sk)) +
         " units; --skeleton-units to set it)");
  } else {
    f.metres_per_unit = 1;
    f.units_from = "assumed (no height to estimate it from)";
    warn(file + ": the skeleton's unit is not given and the markers cannot tell it: metres assumed");
  }
  return f;
}

void require_plausible_fit(const Skeleton& sk, const MarkerFrame& f, double mean_rms_m, const std::string& file) {
  const double height_m = skeleton_height(sk) * f.metres_per_unit;
  if (!(height_m > 0) || mean_rms_m <= 0.05 * height_m) return;
  throw InputError(file, "",
                   "the markers do not fit the skeleton: marker RMS " + format("%.1f", 1e3 * mean_rms_m) +
                       " mm mean is " + format("%.0f", 100 * mean_rms_m / height_m) + "% of its height (" +
                       format("%.2f", height_m) + " m), not motion but a wrong unit or axis: the skeleton's unit was " +
                       format("%g", f.metres_per_unit) + " m (" + f.units_from + "), the markers' up axis " +
                       std::string(1, f.up) + " (" + f.up_from +
                       "); check --skeleton-units and --marker-up. Nothing was written");
}

}  // namespace animkit::mocap
