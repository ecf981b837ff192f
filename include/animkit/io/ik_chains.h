#pragma once
// IK chain descriptions from JSON (../shared/bench/ik/chains.json, format in its README).
#include <string>
#include <vector>

#include "animkit/ik/model.h"

namespace animkit {

/// Reads a chains.json file (format: ../shared/bench/ik/README.md). URDF semantics:
/// T_tip(q) = Π_i Trans(xyz_i)·Rot(origin_i)·Motion_i(q_i) · Trans(tip.xyz)·Rot(tip).
/// Throws InputError naming the JSON path of any malformed field.
std::vector<ik::ChainDescription> load_ik_chains(const std::string& path);

}  // namespace animkit
