// libFuzzer target: the AMC reader, against a real skeleton (CMU subject 01's), and the clip it
// makes must turn any byte string into motion or an InputError.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/asf.h"
#include "animkit/scene/pose.h"

static animkit::AsfData* g_asf = nullptr;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_asf = new animkit::AsfData(animkit::load_asf(ANIMKIT_FUZZ_ASF));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    const animkit::AmcData m = animkit::parse_amc(reinterpret_cast<const char*>(data), size, *g_asf, "fuzz-input");
    if (m.frame_count() > 2000) return 0;  // valid but long: the reader is what is fuzzed
    const animkit::Scene s = animkit::asf_to_scene(*g_asf, &m);
    animkit::PoseWorkspace ws;
    animkit::PosedScene posed;
    animkit::pose_scene(s, &s.clips[0], 0.05f, {}, ws, posed);
  } catch (const animkit::InputError&) {
  }
  return 0;
}
