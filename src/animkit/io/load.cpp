#include "animkit/io/load.h"

#include <filesystem>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/io/osim.h"
#include "animkit/scene/cage_rig.h"

namespace animkit {

Scene load_scene(const std::string& path, bool bind) {
  LoadOptions o;
  o.bind_cages = bind;
  return load_scene(path, o);
}

Scene load_scene(const std::string& path, const LoadOptions& options) {
  const std::string ext = file_extension(path);
  if (ext == ".gltf" || ext == ".glb") {
    Scene s = load_gltf(path, options.gltf);
    if (options.bind_cages) bind_cages(s);
    return s;
  }
  if (ext == ".bvh") {
    Scene s = bvh_to_scene(load_bvh(path), std::filesystem::path(path).stem().string());
    s.source = path;
    return s;
  }
  if (ext == ".osim") return osim_to_scene(load_osim(path), path);  // the body tree at its default pose
  throw InputError(path, "", "unknown file type \"" + ext + "\" (animkit reads .gltf, .glb, .bvh and .osim)");
}

void save_scene(const Scene& scene, const Clip* clip, const std::string& path, const std::string& euler_order, double fps) {
  const std::string ext = file_extension(path);
  if (ext == ".gltf" || ext == ".glb") return save_gltf(scene, path);
  if (ext == ".bvh") {
    BvhExportOptions o;
    o.euler_order = euler_order;
    o.fps = fps;
    return save_bvh(scene_to_bvh(scene, clip, o), path);
  }
  throw InputError(path, "", "unknown output type \"" + ext + "\" (animkit writes .gltf, .glb and .bvh)");
}

}  // namespace animkit
