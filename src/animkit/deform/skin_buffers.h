#pragma once
// What every skinning job (linear blend, rigid, dual quaternion) checks about its mesh spans:
// one definition, so the jobs cannot drift apart. Internal to the deform module.
#include <cstdint>
#include <span>
#include <string>

namespace animkit::detail {

inline bool spans_overlap(std::span<const float> a, std::span<const float> b) {
  if (a.empty() || b.empty()) return false;
  return a.data() < b.data() + b.size() && b.data() < a.data() + a.size();
}

/// Sizes agree (positions a multiple of 3, joints and weights vertex_count × influences,
/// normals as many as positions or none) and no output overlaps an input or the other output.
template <class Job>
bool skin_buffers_ok(const Job& job, std::string* why) {
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
  if (job.influences <= 0) return fail("influences must be positive");
  if (job.in_positions.size() % 3) return fail("positions are not a multiple of 3 floats");
  const size_t n = job.in_positions.size() / 3;
  if (job.out_positions.size() != job.in_positions.size()) return fail("output positions size differs from input");
  if (job.joints.size() != n * job.influences || job.weights.size() != n * job.influences)
    return fail("joints/weights size is not vertex_count × influences");
  if (!job.out_normals.empty() && job.in_normals.size() != job.in_positions.size())
    return fail("normals size differs from positions");
  if (!job.out_normals.empty() && job.out_normals.size() != job.in_normals.size())
    return fail("output normals size differs from input");
  if (spans_overlap(job.in_positions, job.out_positions) || spans_overlap(job.in_normals, job.out_normals) ||
      spans_overlap(job.in_positions, job.out_normals) || spans_overlap(job.in_normals, job.out_positions) ||
      spans_overlap(job.out_positions, job.out_normals))
    return fail("input and output buffers overlap");
  return true;
}

/// Largest joint index in the span (0 if empty); vectorised (skinning.cpp).
uint16_t max_joint_index(std::span<const uint16_t> joints);

}  // namespace animkit::detail
