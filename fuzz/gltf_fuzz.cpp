// libFuzzer target: the glTF importer must turn any byte string into a Scene or an InputError,
// never a crash, a hang, a leak or undefined behaviour. Built with clang, ASan and UBSan.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/io/gltf.h"
#include "animkit/scene/cage_rig.h"
#include "animkit/scene/pose.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    // No base directory: external URIs must not reach the file system from fuzz input.
    animkit::Scene s = animkit::load_gltf_from_memory(data, size, "fuzz-input", "/nonexistent-fuzz-dir");
    animkit::bind_cages(s);  // as load_scene does: a cage rig's coordinates before posing
    // A scene that loads must also pose.
    animkit::PoseWorkspace ws;
    animkit::PosedScene posed;
    animkit::PoseOptions opt;
    for (size_t c = 0; c < s.clips.size() && c < 2; ++c) animkit::pose_scene(s, &s.clips[c], 0.5f, opt, ws, posed);
    if (s.clips.empty()) animkit::pose_scene(s, nullptr, 0.0f, opt, ws, posed);
  } catch (const animkit::InputError&) {
  }
  return 0;
}
