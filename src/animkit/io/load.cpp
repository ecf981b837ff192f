#include "animkit/io/load.h"

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/gltf.h"

namespace animkit {

Scene load_scene(const std::string& path) {
  const std::string ext = file_extension(path);
  if (ext == ".gltf" || ext == ".glb") return load_gltf(path);
  throw InputError(path, "", "unknown file type \"" + ext + "\" (animkit reads .gltf and .glb)");
}

}  // namespace animkit
