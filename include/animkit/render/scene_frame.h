#pragma once
// From a posed scene to what the renderer draws: mesh views, bones, joints; the box an
// animation sweeps (for framing); the sample times and caption of a rendered clip.
#include <span>
#include <string>
#include <vector>

#include "animkit/render/camera.h"
#include "animkit/render/renderer.h"
#include "animkit/scene/pose.h"

namespace animkit::render {

struct SceneDrawOptions {
  bool meshes = true;
  bool skeleton = false;  ///< bones and joints (always drawn for a scene without meshes, e.g. BVH)
  bool cages = false;     ///< the cages of cage rigs too, as edges (else hidden)
};

/// The nodes drawn as the skeleton: the union of the skins' joints, or every node when the
/// scene has no skin (BVH, rigid node animation). Sorted by node index.
std::vector<int> skeleton_nodes(const Scene& scene);

/// The frame's content, viewing `posed` (which must outlive the result) and the scene's
/// triangle indices, with each primitive's material (and, given `textures`, its decoded base
/// colour texture: without it materials are drawn untextured). Bones join each skeleton node to its nearest ancestor in the skeleton.
FrameContent scene_frame(const Scene& scene, const PosedScene& posed, const SceneDrawOptions& options,
                         TextureCache* textures = nullptr);

/// The box around everything drawn at the given times (meshes, and the skeleton when it is
/// drawn or the scene has no meshes). One pose per time, in order, with one workspace. With
/// `follow_node` >= 0, each time's box is taken relative to that node's horizontal position
/// (x, z) at that time: the room a camera following it needs.
Bounds3 animation_bounds(const Scene& scene, const Clip* clip, std::span<const float> times, const PoseOptions& pose,
                         const SceneDrawOptions& options, int follow_node = -1);

/// The node "--follow NAME" means: a node by name, or for "root" the root of the skeleton
/// (skeleton_nodes' first node whose parent is not one of them). InputError listing the
/// closest names otherwise.
int follow_node(const Scene& scene, const std::string& name);

/// Times of an animation's frames: `fps` frames per second from `start` for `duration`
/// seconds (at least one frame; the end is excluded so that a looping clip does not repeat
/// its first pose). Throws InputError for a non-positive or non-finite fps or duration, or
/// more than `max_frames` frames.
std::vector<float> frame_times(double start, double duration, double fps, size_t max_frames = 100000);

/// "Walk  frame 3/30  t = 0.100 s" (the clip name left out when empty; frame numbers from 1).
std::string frame_caption(const std::string& clip, int frame, int frame_count, double time);

}  // namespace animkit::render
