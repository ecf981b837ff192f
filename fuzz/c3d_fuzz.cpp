// libFuzzer target: the C3D reader must turn any bytes into markers or an InputError.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/c3d.h"

static void quiet(const std::string&) {}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  animkit::set_warning_sink(&quiet);
  try {
    (void)animkit::parse_c3d(data, size, "fuzz-input");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
