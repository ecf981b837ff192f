#pragma once
// Format dispatch: one entry point for every scene file animkit reads or writes.
#include <optional>
#include <string>

#include "animkit/io/asf.h"
#include "animkit/io/bvh.h"
#include "animkit/io/gltf.h"
#include "animkit/core/markers.h"
#include "animkit/io/osim.h"
#include "animkit/scene/scene.h"

namespace animkit {

/// How load_scene reads a file.
struct LoadOptions {
  bool bind_cages = true;  ///< compute cage rigs' coordinates (false: structure only)
  GltfReadOptions gltf;    ///< what a glTF may reference outside its own bytes
  std::string asf;         ///< the skeleton of an .amc; empty: beside it by CMU's naming (find_asf_for_amc)
  double amc_fps = 120;    ///< an .amc's frame rate (the file holds none; CMU captured at 120 Hz)
  /// An OpenSim motion (.mot, .sto: the model's coordinates over time) for an .osim: the scene
  /// gets it as a clip (osim_motion_clip). Empty: none; given with another format: an error.
  std::string motion;
};

/// Loads a scene by extension: .gltf/.glb (glTF 2.0), .bvh (one clip named after the file),
/// .osim (the body tree at its default pose; with options.motion, that motion as a clip), .asf (an Acclaim skeleton at rest) or .amc (its
/// motion, one clip named after the file, with the skeleton `options.asf` or beside it).
/// Throws InputError for an unknown format or a malformed file, also when memory runs out
/// (naming the file, never std::bad_alloc). Cage rigs are bound
/// (bind_cages: their coordinates computed) unless `bind` is false (structure only, e.g. for
/// `animkit info`).
Scene load_scene(const std::string& path, const LoadOptions& options);
Scene load_scene(const std::string& path, bool bind = true);

/// A skeleton to solve motion for (or retarget onto), with what its format keeps beside the
/// scene: a BVH's channel layout (to write motion back in it), an OpenSim model (its markers).
struct SkeletonSource {
  Scene scene;  ///< source = the path
  std::optional<BvhData> bvh;
  std::optional<OsimModel> osim;
  std::optional<AsfData> asf;  ///< an Acclaim skeleton's bones (their dof say how each joint turns)
  /// Metres per unit as the file declares it: an ASF's :units, glTF's and OpenSim's metres; 0
  /// for a BVH, which does not say.
  double metres_per_unit = 0;
};
/// By extension: .bvh, .glb/.gltf (its rest pose), .osim (an OpenSim 4 model, a ball joint per
/// body), .asf/.amc (the Acclaim skeleton; lengths in the file's unit, 0.0254 / `:units length`
/// metres). Errors as load_scene.
SkeletonSource load_skeleton_source(const std::string& path, const LoadOptions& options = {});

/// Metres per unit as a scene or skeleton file declares it (SkeletonSource::metres_per_unit):
/// an ASF's :units (for an .amc, its skeleton's), 1 for glTF and OpenSim (metres by their
/// specifications), 0 for a BVH, which does not say.
double declared_metres_per_unit(const std::string& path, const LoadOptions& options = {});

/// Loads marker trajectories by extension: .c3d or .trc (in metres, the file's own axes).
/// `option` names the command-line option in the message for another extension.
MarkerTrajectories load_markers(const std::string& path, const std::string& option = "");

/// Writes a scene by extension: .gltf/.glb (all clips) or .bvh (`clip` sampled at `fps`,
/// 0 = its own rate, rotations as Euler angles in `euler_order`; empty: each joint's own order, else ZXY).
void save_scene(const Scene& scene, const Clip* clip, const std::string& path, const std::string& euler_order = "",
                double fps = 0);

}  // namespace animkit
