// libFuzzer target: OpenSim IK setup / task files (the XML reader and the IKMarkerTask weights)
// must turn any bytes into weights or an InputError.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/osim.h"

static void quiet(const std::string&) {}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  animkit::set_warning_sink(&quiet);
  try {
    (void)animkit::parse_osim_marker_weights(reinterpret_cast<const char*>(data), size, "fuzz-input");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
