// libFuzzer target: the OBJ reader must turn any byte string into a mesh or an InputError (no
// crash, hang, leak or undefined behaviour); a mesh it accepts then goes through the cage
// checks, which must also only ever throw InputError.
#include <cstddef>
#include <cstdint>

#include "animkit/core/error.h"
#include "animkit/deform/cage_mesh.h"
#include "animkit/io/obj.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const animkit::ScopedWarningHandler quiet([](const std::string&) {});  // warnings are not failures
  try {
    const animkit::ObjMesh m = animkit::parse_obj(reinterpret_cast<const char*>(data), size, "fuzz-input");
    animkit::CageFaces F(static_cast<Eigen::Index>(m.triangle_count()), 3);
    for (size_t t = 0; t < m.triangle_count(); ++t)
      for (int k = 0; k < 3; ++k) F(t, k) = static_cast<int>(m.triangles[3 * t + k]);
    animkit::validate_cage(m.positions, F, "fuzz-input");
  } catch (const animkit::InputError&) {
  }
  return 0;
}
