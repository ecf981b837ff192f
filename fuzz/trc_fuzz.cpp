// libFuzzer target: the TRC reader (and writer on what it read) must never crash.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/trc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    const animkit::MarkerTrajectories m = animkit::parse_trc(reinterpret_cast<const char*>(data), size, "fuzz-input");
    if (m.frame_count() < 5000) (void)animkit::format_trc(m, "x.trc");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
