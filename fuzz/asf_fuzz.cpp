// libFuzzer target: the ASF reader (and its conversion to a posable Scene) must turn any byte
// string into a skeleton or an InputError: no crash, hang, leak or undefined behaviour.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/asf.h"
#include "animkit/scene/pose.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    const animkit::AsfData a = animkit::parse_asf(reinterpret_cast<const char*>(data), size, "fuzz-input");
    const animkit::Scene s = animkit::asf_to_scene(a, nullptr);
    animkit::PoseWorkspace ws;
    animkit::PosedScene posed;
    animkit::pose_scene(s, nullptr, 0, {}, ws, posed);
  } catch (const animkit::InputError&) {
  }
  return 0;
}
