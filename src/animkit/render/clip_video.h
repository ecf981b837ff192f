#pragma once
// One call from a clip to a GIF/MP4: frames at a rate over the clip, auto-framed camera,
// captions. The demo uses it; `animkit render` does the same with its own options.
#include <functional>
#include <string>

#include "animkit/render/scene_frame.h"

namespace animkit::render {

struct ClipVideoOptions {
  int width = 320, height = 240;
  double fps = 25;
  SceneDrawOptions draw;
  PoseOptions pose;
  bool caption = true;
};

/// Renders `clip` (nullptr: the rest pose, one frame) from its start over its duration and
/// writes `path` (.gif or .mp4) through VideoWriter. `progress(done, total)` is called after
/// each frame. Returns the number of frames. Throws InputError (nothing is left on failure).
int write_clip_video(const Scene& scene, const Clip* clip, const std::string& path, const ClipVideoOptions& options,
                     const std::function<void(int, int)>& progress = {});

}  // namespace animkit::render
