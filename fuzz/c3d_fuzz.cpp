// libFuzzer target: the C3D reader must turn any bytes into markers or an InputError.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/c3d.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    (void)animkit::parse_c3d(data, size, "fuzz-input");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
