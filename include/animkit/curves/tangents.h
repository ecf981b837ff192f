#pragma once
// Tangent rules for interpolating Hermite curves over non-uniform knots: Catmull-Rom, cardinal
// (tension) and Kochanek-Bartels (tension, continuity, bias). Tangents are time derivatives.
//
// With h_i = t_{i+1} - t_i, chord slopes d_i = (p_{i+1} - p_i) / h_i and the weight
// a_i = h_i / (h_{i-1} + h_i), the non-uniform Catmull-Rom tangent at an interior knot is
//   m_i = a_i d_{i-1} + (1 - a_i) d_i = (h_i d_{i-1} + h_{i-1} d_i) / (h_{i-1} + h_i),
// the derivative at t_i of the parabola through the three keys (exact for quadratics). On
// uniform knots it is the classic (p_{i+1} - p_{i-1}) / (2h).
// Kochanek-Bartels generalises it with the same weights (T = tension, C = continuity, B = bias):
//   out_i = (1-T) [ (1+C)(1+B) a_i d_{i-1} + (1-C)(1-B) (1-a_i) d_i ]
//   in_i  = (1-T) [ (1-C)(1+B) a_i d_{i-1} + (1+C)(1-B) (1-a_i) d_i ]
// which is the original 1984 formula on uniform knots and Catmull-Rom for T = C = B = 0.
// Cardinal: (1-T) times Catmull-Rom.
// End-point rule (all three): the one-sided chord slope scaled by (1-T), m_0 = (1-T) d_0 and
// m_{n-1} = (1-T) d_{n-2}, for both in and out (continuity and bias need two neighbours).
#include <Eigen/Core>
#include <vector>

#include "animkit/curves/hermite_spline.h"

namespace animkit::curves {

/// Incoming and outgoing tangents per knot (n×dim each).
struct TangentPair {
  Eigen::MatrixXd in, out;
};

/// Kochanek-Bartels parameters of one key; all zero gives Catmull-Rom.
struct KbParams {
  double tension = 0, continuity = 0, bias = 0;
};

/// Non-uniform Catmull-Rom tangents (n×dim) for values (n×dim) at times; n >= 2.
Eigen::MatrixXd catmull_rom_tangents(const Eigen::VectorXd& times, const Eigen::MatrixXd& values);

/// Cardinal tangents: (1 - tension) × Catmull-Rom; tension 1 gives zero tangents.
Eigen::MatrixXd cardinal_tangents(const Eigen::VectorXd& times, const Eigen::MatrixXd& values, double tension);

/// Kochanek-Bartels in/out tangents with the same parameters at every key.
TangentPair kochanek_bartels_tangents(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                      const KbParams& params);

/// Kochanek-Bartels in/out tangents with per-key parameters (one per knot).
TangentPair kochanek_bartels_tangents(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                      const std::vector<KbParams>& params);

/// Catmull-Rom spline through the keys (C1).
HermiteSpline catmull_rom_spline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                 Extrapolation extrapolation = Extrapolation::Clamp);

/// Kochanek-Bartels spline through the keys (C1 only where continuity is 0).
HermiteSpline kochanek_bartels_spline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values,
                                      const KbParams& params, Extrapolation extrapolation = Extrapolation::Clamp);

}  // namespace animkit::curves
