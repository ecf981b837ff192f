#include "animkit/io/load.h"

#include <filesystem>
#include <new>
#include <stdexcept>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/asf.h"
#include "animkit/io/bvh.h"
#include "animkit/io/c3d.h"
#include "animkit/io/gltf.h"
#include "animkit/io/osim.h"
#include "animkit/io/storage.h"
#include "animkit/io/trc.h"
#include "animkit/scene/cage_rig.h"

namespace animkit {

Scene load_scene(const std::string& path, bool bind) {
  LoadOptions o;
  o.bind_cages = bind;
  return load_scene(path, o);
}

namespace {
// Every reader bounds what it allocates by what it reads; a file that is simply larger than the
// machine still gets a message naming it.
template <class F>
auto guarded(const std::string& path, F&& f) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    throw InputError(path, "", "too large to load on this machine (out of memory)");
  } catch (const std::length_error&) {
    throw InputError(path, "", "too large to load (a size beyond what can be allocated)");
  }
}

Scene load_scene_unguarded(const std::string& path, const LoadOptions& options) {
  const std::string ext = file_extension(path);
  if (!options.motion.empty() && ext != ".osim")
    throw InputError(options.motion, "", "a motion (.mot) drives an OpenSim model (.osim), and " + path + " is not one");
  if (ext == ".gltf" || ext == ".glb" || ext == ".vrm") {  // a VRM is a GLB (with VRMC_vrm)
    Scene s = load_gltf(path, options.gltf);
    if (options.bind_cages) bind_cages(s);
    return s;
  }
  if (ext == ".bvh") {
    Scene s = bvh_to_scene(load_bvh(path), std::filesystem::path(path).stem().string());
    s.source = path;
    return s;
  }
  if (ext == ".osim") {  // the body tree at its default pose, and a motion in its coordinates
    const OsimModel model = load_osim(path);
    Scene s = osim_to_scene(model, path);
    if (!options.motion.empty())
      s.clips.push_back(guarded(options.motion, [&] {
        return osim_motion_clip(model, s.skeleton, load_storage(options.motion), options.motion, path);
      }));
    return s;
  }
  if (ext == ".asf" || ext == ".amc") {
    Scene s = load_acclaim_scene(path, options.asf, options.amc_fps);
    s.source = path;
    return s;
  }
  throw InputError(path, "",
                   "unknown file type \"" + ext + "\" (animkit reads .gltf, .glb, .bvh, .osim, .asf and .amc)");
}

}  // namespace

Scene load_scene(const std::string& path, const LoadOptions& options) {
  return guarded(path, [&] { return load_scene_unguarded(path, options); });
}

SkeletonSource load_skeleton_source(const std::string& path, const LoadOptions& options) {
  return guarded(path, [&] {
    SkeletonSource out;
    const std::string ext = file_extension(path);
    if (ext == ".bvh") {
      out.bvh = load_bvh(path);
      out.scene = bvh_to_scene(*out.bvh, "skeleton");
    } else if (ext == ".osim") {
      out.osim = load_osim(path);
      out.scene = osim_to_scene(*out.osim, path);
    } else if (ext == ".asf" || ext == ".amc") {
      out.asf = load_asf(ext == ".asf" ? path : find_asf_for_amc(path, options.asf));
      if (ext == ".asf") {
        out.scene = asf_to_scene(*out.asf, nullptr);
      } else {
        const AmcData amc = load_amc(path, *out.asf);
        AcclaimSceneOptions ao;
        ao.fps = options.amc_fps;
        out.scene = asf_to_scene(*out.asf, &amc, ao);
      }
    } else {
      out.scene = load_scene_unguarded(path, options);
    }
    out.scene.source = path;
    out.metres_per_unit = out.asf ? out.asf->metres_per_unit() : declared_metres_per_unit(path, options);
    return out;
  });
}

double declared_metres_per_unit(const std::string& path, const LoadOptions& options) {
  const std::string ext = file_extension(path);
  if (ext == ".bvh") return 0;
  if (ext == ".asf") return guarded(path, [&] { return load_asf(path).metres_per_unit(); });
  if (ext == ".amc") return guarded(path, [&] { return load_asf(find_asf_for_amc(path, options.asf)).metres_per_unit(); });
  return 1;
}

MarkerTrajectories load_markers(const std::string& path, const std::string& option) {
  return guarded(path, [&] {
    const std::string ext = file_extension(path);
    if (ext == ".c3d") return load_c3d(path).markers;
    if (ext == ".trc") return load_trc(path);
    throw InputError(path, option, "unknown extension \"" + ext + "\": markers are read from .c3d or .trc");
  });
}

void save_scene(const Scene& scene, const Clip* clip, const std::string& path, const std::string& euler_order,
                double fps) {
  const std::string ext = file_extension(path);
  if (ext == ".gltf" || ext == ".glb" || ext == ".vrm") return save_gltf(scene, path);
  if (ext == ".bvh") {
    BvhExportOptions o;
    o.euler_order = euler_order;
    o.fps = fps;
    return save_bvh(scene_to_bvh(scene, clip, o), path);
  }
  throw InputError(path, "", "unknown output type \"" + ext + "\" (animkit writes .gltf, .glb and .bvh)");
}

}  // namespace animkit
