// libFuzzer target: the OpenSim table reader (.mot, .sto), its writer on what it read, and the
// motion → clip on arm26 must never crash.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/osim.h"
#include "animkit/io/storage.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  static const animkit::OsimModel model = animkit::load_osim(ANIMKIT_FUZZ_OSIM);
  static const animkit::Scene scene = animkit::osim_to_scene(model, "arm26.osim");
  try {
    const animkit::StorageTable t = animkit::parse_storage(reinterpret_cast<const char*>(data), size, "fuzz-input");
    if (t.times.size() < 5000) (void)animkit::storage_text(t);
    (void)animkit::osim_motion_clip(model, scene.skeleton, t, "fuzz-input", "arm26.osim");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
