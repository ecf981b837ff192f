#include "animkit/render/clip_video.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/render/image.h"
#include "animkit/render/video.h"

namespace animkit::render {

MarkerFrame markers_at(const MarkerTrajectories& m, double t) {
  MarkerFrame f;
  if (m.frame_count() == 0) return f;
  const long frame = std::lround(t * (m.rate > 0 ? m.rate : 1));
  const int row = static_cast<int>(std::clamp<long>(frame, 0, m.frame_count() - 1));
  f.names = m.names;
  for (int k = 0; k < m.marker_count(); ++k) {
    const Eigen::Vector3d p = m.at(row, k);
    f.positions.push_back(p.cast<float>());
    f.valid.push_back(m.valid(row, k) && p.allFinite());
  }
  return f;
}

void attach_solved(MarkerFrame& frame, const MarkerTrajectories& solved, double t) {
  if (solved.frame_count() == 0) return;
  const long fi = std::lround(t * (solved.rate > 0 ? solved.rate : 1));
  const int row = static_cast<int>(std::clamp<long>(fi, 0, solved.frame_count() - 1));
  frame.solved.assign(frame.names.size(), Vec3::Constant(std::numeric_limits<float>::quiet_NaN()));
  for (size_t k = 0; k < frame.names.size(); ++k) {
    const int i = solved.find(frame.names[k]);
    if (i >= 0 && solved.valid(row, i)) frame.solved[k] = solved.at(row, i).cast<float>();
  }
}

void check_output(const std::string& path) {
  const std::string ext = file_extension(path);
  if (ext != ".png" && ext != ".gif" && ext != ".mp4")
    throw InputError(path, "--out", "unknown extension \"" + ext + "\": render writes .png, .gif or .mp4");
  if (ext != ".png") {
    if (const std::string why = ffmpeg_problem(); !why.empty())
      throw EnvironmentError(path, "cannot write video: " + why);
  }
  // Created exclusively (never through a link) and removed again.
  std::remove(create_temporary_beside(path).c_str());
}

std::vector<float> clip_frame_times(const Clip* clip, const ClipVideoOptions& o, bool still) {
  const double start = clip ? clip->start_time() : 0.0, length = clip ? clip->duration() : 0.0;
  if (still) return {o.still_time.value_or(static_cast<float>(start))};
  return frame_times(start, o.duration.value_or(length), o.fps);
}

int render_clip_frames(const Scene& scene, const Clip* clip, std::span<const float> times, const ClipVideoOptions& o,
                       const std::function<void(const Image&, int, int)>& sink) {
  validate_image_size(o.width, o.height);
  const double start = clip ? clip->start_time() : 0.0, length = clip ? clip->duration() : 0.0;
  // Frame the whole clip (sampled at 30 fps, at most 600 poses) so that stills of one clip share
  // a camera.
  std::vector<float> framing(times.begin(), times.end());
  if (clip && length > 0) {
    framing = frame_times(start, length, std::min(30.0, 600.0 / length));
    framing.push_back(static_cast<float>(start + length));
    framing.insert(framing.end(), times.begin(), times.end());
  }
  const int follow = o.follow.empty() || o.camera ? -1 : follow_node(scene, o.follow);
  Bounds3 box = animation_bounds(scene, clip, framing, o.pose, o.draw, follow);
  if (o.markers && follow < 0)
    for (float t : framing) {
      const MarkerFrame mf = markers_at(*o.markers, t - start);
      for (size_t k = 0; k < mf.positions.size(); ++k)
        if (mf.valid[k]) box.add(mf.positions[k]);
    }
  if (box.empty()) throw InputError(scene.source, "", "nothing to draw: the scene has no meshes and no nodes");

  RenderSettings settings;
  settings.width = o.width;
  settings.height = o.height;
  const float aspect = float(o.width) / float(o.height);
  settings.camera = o.camera ? *o.camera : frame_bounds(box, aspect, o.framing);
  settings.ground = ground_for_bounds(box);
  settings.draw_ground = o.ground;
  settings.wireframe = o.wireframe;
  settings.marker_labels = o.marker_labels;
  Renderer renderer;
  TextureCache textures(scene);
  PoseWorkspace ws;
  PosedScene posed;
  PoseOptions pose = o.pose;
  pose.meshes = o.draw.meshes;
  const int n = static_cast<int>(times.size());
  for (int k = 0; k < n; ++k) {
    pose_scene(scene, clip, times[k], pose, ws, posed);
    if (follow >= 0) {  // the room around the followed node, where it is now (the ground's lines stay put)
      const Vec3 at(posed.node_world[follow](0, 3), 0, posed.node_world[follow](2, 3));
      Bounds3 here;
      here.add(Vec3(box.lo + at));
      here.add(Vec3(box.hi + at));
      settings.camera = frame_bounds(here, aspect, o.framing);
      settings.ground = ground_for_bounds(here);
    }
    FrameContent content = scene_frame(scene, posed, o.draw, &textures);
    if (o.markers) {
      content.markers = markers_at(*o.markers, times[k] - start);
      if (o.solved_markers) attach_solved(content.markers, *o.solved_markers, times[k] - start);
    }
    if (o.caption) content.caption = frame_caption(clip ? clip->name : "", k + 1, n, times[k]);
    sink(renderer.render(content, settings), k, n);
  }
  return n;
}

Image render_still(const Scene& scene, const Clip* clip, const ClipVideoOptions& options) {
  const std::vector<float> times = clip_frame_times(clip, options, true);
  Image out;
  render_clip_frames(scene, clip, times, options, [&](const Image& image, int, int) { out = image; });
  return out;
}

int write_clip_video(const Scene& scene, const Clip* clip, const std::string& path, const ClipVideoOptions& o,
                     const std::function<void(int, int)>& progress) {
  check_output(path);
  const bool still = file_extension(path) == ".png";
  validate_image_size(o.width, o.height);
  std::optional<VideoWriter> video;
  if (!still) video.emplace(path, o.width, o.height, o.fps);
  const std::vector<float> times = clip_frame_times(clip, o, still);
  const int n = render_clip_frames(scene, clip, times, o, [&](const Image& image, int k, int count) {
    if (still)
      save_png(image, path);
    else
      video->add_frame(image);
    if (progress) progress(k + 1, count);
  });
  if (video) video->finish();
  return n;
}

}  // namespace animkit::render
