#pragma once
// One call from a clip to pictures: one image (.png) at a time, or a GIF/MP4 at a rate over the
// clip, with a camera framed on the whole animation (and the markers), captions, and measured
// (and solved) markers drawn over the character. `animkit render` and the demo are this call.
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "animkit/core/markers.h"
#include "animkit/render/camera.h"
#include "animkit/render/scene_frame.h"

namespace animkit::render {

struct ClipVideoOptions {
  int width = 320, height = 240;
  double fps = 25;                  ///< video frames per second
  std::optional<double> duration;   ///< seconds of animation (default: the clip's duration)
  std::optional<float> still_time;  ///< the time of a still image (default: the clip's start)
  std::optional<Camera> camera;     ///< default: framed on the whole clip and the markers
  FramingOptions framing;           ///< the automatic camera's direction (view presets)
  /// The automatic camera moves with this node (its name, or "root": the skeleton's root)
  /// across the ground, at the distance that keeps the whole clip framed around it: a
  /// travelling character stays in view. Empty: a fixed camera on the whole clip.
  std::string follow;
  SceneDrawOptions draw;
  PoseOptions pose;
  bool caption = true;
  bool ground = true;
  bool wireframe = false;
  bool marker_labels = false;  ///< each marker's name beside it
  /// Markers in the scene's frame and units (to_scene_frame), time 0 = the clip's start; the
  /// solved ones (matched by name) are drawn as a line from each measured marker.
  const MarkerTrajectories* markers = nullptr;
  const MarkerTrajectories* solved_markers = nullptr;
};

/// Renders `clip` (nullptr: the rest pose) into `path` by its extension: .png one image at
/// still_time, .gif/.mp4 from the clip's start over `duration` at `fps` (through VideoWriter).
/// `progress(done, total)` is called after each frame. Returns the number of frames. Throws
/// InputError (nothing is left on failure), also for a scene with nothing to draw.
int write_clip_video(const Scene& scene, const Clip* clip, const std::string& path, const ClipVideoOptions& options,
                     const std::function<void(int, int)>& progress = {});

/// The times write_clip_video draws: still_time (default the clip's start) for a still, else
/// from the clip's start over `duration` at `fps`.
std::vector<float> clip_frame_times(const Clip* clip, const ClipVideoOptions& options, bool still);
/// The frames of `clip` at `times`, framed and drawn as write_clip_video draws them, handed to
/// `sink(image, k, count)` one by one. Throws InputError for a bad size or a scene with nothing to
/// draw.
int render_clip_frames(const Scene& scene, const Clip* clip, std::span<const float> times,
                       const ClipVideoOptions& options,
                       const std::function<void(const Image& image, int k, int count)>& sink);
/// One image at options.still_time (default: the clip's start), in memory: what a .png of
/// write_clip_video holds.
Image render_still(const Scene& scene, const Clip* clip, const ClipVideoOptions& options);
/// Refuses an output before anything is loaded or drawn: an extension other than .png, .gif or
/// .mp4, a video without a usable ffmpeg, a path that cannot be created (InputError naming it).
void check_output(const std::string& path);

/// The markers' frame nearest to time t (clamped to the recording).
MarkerFrame markers_at(const MarkerTrajectories& markers, double t);
/// Solved marker positions (e.g. `animkit solve --filled-markers`) matched to `frame` by name.
void attach_solved(MarkerFrame& frame, const MarkerTrajectories& solved, double t);

}  // namespace animkit::render
