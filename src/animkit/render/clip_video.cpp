#include "animkit/render/clip_video.h"

#include "animkit/render/video.h"

namespace animkit::render {

int write_clip_video(const Scene& scene, const Clip* clip, const std::string& path, const ClipVideoOptions& o,
                     const std::function<void(int, int)>& progress) {
  VideoWriter video(path, o.width, o.height, o.fps);  // checks the path and ffmpeg first
  const double start = clip ? clip->start_time() : 0.0, length = clip ? clip->duration() : 0.0;
  const std::vector<float> times = frame_times(start, length, o.fps);
  std::vector<float> framing = times;
  framing.push_back(static_cast<float>(start + length));
  const Bounds3 box = animation_bounds(scene, clip, framing, o.pose, o.draw);
  RenderSettings settings;
  settings.width = o.width, settings.height = o.height;
  settings.camera = frame_bounds(box, float(o.width) / float(o.height));
  settings.ground = ground_for_bounds(box);
  Renderer renderer;
  PoseWorkspace ws;
  PosedScene posed;
  PoseOptions pose = o.pose;
  pose.meshes = o.draw.meshes;
  for (size_t k = 0; k < times.size(); ++k) {
    pose_scene(scene, clip, times[k], pose, ws, posed);
    FrameContent content = scene_frame(scene, posed, o.draw);
    if (o.caption) content.caption = frame_caption(clip ? clip->name : "", int(k) + 1, int(times.size()), times[k]);
    video.add_frame(renderer.render(content, settings));
    if (progress) progress(int(k) + 1, int(times.size()));
  }
  video.finish();
  return static_cast<int>(times.size());
}

}  // namespace animkit::render
