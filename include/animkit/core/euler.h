#pragma once
// Euler angles, the one implementation: BVH channels, OpenSim's body-fixed X-Y-Z orientations
// and the IK's Euler joint limits all use it. Intrinsic (body-fixed) rotations in the order
// given: R = R_a0(θ0)·R_a1(θ1)·R_a2(θ2), radians.
#include <Eigen/Geometry>
#include <array>
#include <string>

namespace animkit {

/// Axis indices (0 = X, 1 = Y, 2 = Z); a0 ≠ a1 ≠ a2 (Tait–Bryan when all differ, proper Euler
/// when a0 = a2).
using EulerAxes = std::array<int, 3>;

/// "ZXY" (case-insensitive, three distinct axes, as BVH's channel orders) → axes; InputError
/// (where "Euler order") otherwise.
EulerAxes parse_euler_order(const std::string& order);

Eigen::Quaterniond quaternion_from_euler(const Eigen::Vector3d& angles, const EulerAxes& axes);

/// One solution, each angle in [−π, π] (Eigen's branch: θ0 from [0, π] before wrapping).
Eigen::Vector3d euler_from_quaternion(const Eigen::Quaterniond& q, const EulerAxes& axes);

/// The other solution of the same rotation (θ0 + π, π − θ1 or −θ1, θ2 + π), in [−π, π].
Eigen::Vector3d other_euler_solution(const Eigen::Vector3d& angles, const EulerAxes& axes);

/// The solution closest to `previous`, each angle unwrapped to within π of it: continuity
/// across frames (pass zeros for the first frame).
Eigen::Vector3d euler_from_quaternion_near(const Eigen::Quaterniond& q, const EulerAxes& axes,
                                           const Eigen::Vector3d& previous);

}  // namespace animkit
