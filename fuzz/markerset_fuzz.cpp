// libFuzzer target: the marker-set JSON reader (structure check, JSON parse, every field against
// a real skeleton, CMU 01_01's) must turn any bytes into a marker set or an InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "animkit/core/error.h"
#include "animkit/io/load.h"
#include "animkit/io/marker_set.h"

static animkit::Scene* g_scene = nullptr;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_scene = new animkit::Scene(animkit::load_scene(ANIMKIT_FUZZ_SKELETON));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    (void)animkit::parse_marker_set(std::string(reinterpret_cast<const char*>(data), size), g_scene->skeleton,
                                    "fuzz-input");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
