// libFuzzer target: the BVH reader (and its conversion to a posable Scene) must turn any byte
// string into data or an InputError: no crash, hang, leak or undefined behaviour.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/bvh.h"
#include "animkit/scene/pose.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    const animkit::BvhData b = animkit::parse_bvh(reinterpret_cast<const char*>(data), size, "fuzz-input");
    if (b.frame_count() > 2000) return 0;  // valid but long: the reader is what is fuzzed
    const animkit::Scene s = animkit::bvh_to_scene(b, "fuzz");
    animkit::PoseWorkspace ws;
    animkit::PosedScene posed;
    animkit::pose_scene(s, &s.clips[0], 0.05f, {}, ws, posed);
    (void)animkit::format_bvh(b);
  } catch (const animkit::InputError&) {
  }
  return 0;
}
