// libFuzzer target: the XML reader and the OpenSim model reader on what it read (the skeleton
// and the marker placements) must never crash.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/osim.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    const animkit::OsimModel model = animkit::parse_osim(reinterpret_cast<const char*>(data), size, "fuzz-input");
    const animkit::Scene scene = animkit::osim_to_scene(model, "fuzz-input");
    (void)animkit::osim_marker_placements(model, scene.skeleton, "fuzz-input");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
