// libFuzzer target: OpenSim IK setup / task files (the XML reader and the IKMarkerTask weights)
// must turn any bytes into weights or an InputError.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/osim.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    (void)animkit::parse_osim_marker_weights(reinterpret_cast<const char*>(data), size, "fuzz-input");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
