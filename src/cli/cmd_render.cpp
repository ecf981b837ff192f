// animkit render FILE [--clip C] [--time T | --fps F [--duration D]] [--skinning lbs|dqs|rigid]
//                [--skeleton] [--cage] [--markers M.(c3d|trc)] [--size WxH] [--camera E/T/U] --out OUT.(png|gif|mp4)
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/c3d.h"
#include "animkit/io/load.h"
#include "animkit/io/trc.h"
#include "animkit/mocap/tracker.h"
#include "animkit/render/camera.h"
#include "animkit/render/image.h"
#include "animkit/render/renderer.h"
#include "animkit/render/scene_frame.h"
#include "animkit/render/video.h"
#include "animkit/scene/pose.h"
#include "cli_common.h"

namespace animkit::cli {

namespace {

/// Marker trajectories in the scene's frame and units: from metres into `metres_per_unit`
/// scene units, and a Z-up file (C3D's POINT:Y_SCREEN, or `up`) turned to Y-up, exactly as
/// `animkit solve` does. Returns the up axis used, so a solved-markers file can follow.
MarkerTrajectories load_markers_in(const std::string& path, double metres_per_unit, char up, char* used_up = nullptr) {
  const MarkerTrajectories m = load_markers(path, "--markers");
  const char u = up ? up : m.up_axis ? m.up_axis : 'y';
  if (used_up) *used_up = u;
  return mocap::to_skeleton_frame(m, metres_per_unit, u);
}

/// Solved marker positions (e.g. `animkit solve --filled-markers`) matched to `frame` by name.
void attach_solved(render::MarkerFrame& frame, const MarkerTrajectories& solved, double t) {
  if (solved.frame_count() == 0) return;
  const long fi = std::lround(t * (solved.rate > 0 ? solved.rate : 1));
  const int row = static_cast<int>(std::clamp<long>(fi, 0, solved.frame_count() - 1));
  frame.solved.assign(frame.names.size(), Vec3::Constant(std::numeric_limits<float>::quiet_NaN()));
  for (size_t k = 0; k < frame.names.size(); ++k) {
    const int i = solved.find(frame.names[k]);
    if (i >= 0 && solved.valid(row, i)) frame.solved[k] = solved.at(row, i).cast<float>();
  }
}

/// The markers' frame nearest to time t (clamped to the recording).
render::MarkerFrame markers_at(const MarkerTrajectories& m, double t) {
  render::MarkerFrame f;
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

/// Creates (exclusively, never through a link) and removes a temporary beside the output: an
/// unwritable output is an error before any loading or rendering happens.
void check_writable(const std::string& path) { std::remove(create_temporary_beside(path).c_str()); }

void progress(int done, int total, bool tty) {
  if (!tty || total < 2) return;
  const int width = 30, filled = done * width / total;
  std::fprintf(stderr, "\ranimkit: rendering [%.*s%*s] %d/%d frames", filled, "##############################", width - filled, "",
               done, total);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace

Runner add_render(CLI::App& app) {
  struct Opts {
    SkinningMethod skinning = SkinningMethod::Linear;
    std::string file, clip, markers, solved_markers, marker_up, units = "m", size = "640x480", camera, out;
    double time = 0, fps = 0, duration = -1;
    bool skeleton = false, cages = false, wireframe = false, no_ground = false, no_caption = false, no_mesh = false;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("FILE", o->file, "Scene file (.gltf, .glb, .bvh)")->required();
  app.add_option("--clip", o->clip, "Clip name or index (default: the first clip, if any)");
  auto* time = app.add_option("--time", o->time, "Time in seconds of a single image (default: the clip's start)");
  auto* fps = app.add_option("--fps", o->fps, "Frames per second of a .gif/.mp4 (default 25 for GIF, 30 for MP4)");
  auto* duration = app.add_option("--duration", o->duration, "Seconds of animation (default: the clip's duration)");
  time->excludes(fps);
  time->excludes(duration);
  fps->excludes(time);
  duration->excludes(time);
  add_skinning_option(app, &o->skinning);
  app.add_flag("--skeleton", o->skeleton, "Draw the skeleton (bones and joints) over the meshes");
  app.add_flag("--wireframe", o->wireframe, "Draw mesh edges over the shaded surface");
  app.add_flag("--cage", o->cages, "Draw the cages of cage rigs as their edges (hidden by default)");
  app.add_flag("--no-mesh", o->no_mesh, "Leave the meshes out (skeleton only)");
  app.add_flag("--no-ground", o->no_ground, "Leave out the ground grid");
  app.add_flag("--no-caption", o->no_caption, "Leave out the frame/time caption");
  app.add_option("--markers", o->markers, "Draw marker positions from a .c3d or .trc file (time 0 = its first frame)");
  app.add_option("--solved-markers", o->solved_markers,
                 "With --markers: draw a line from each marker to its solved position (a .trc from `solve --filled-markers`)");
  app.add_option("--skeleton-units", o->units, "Scene length unit for the markers: m, cm, mm, in or metres per unit (default m)");
  app.add_option("--marker-up", o->marker_up, "Up axis of the marker files: y or z (default: from the C3D, else y)")
      ->check(CLI::IsMember({"y", "z"}));
  app.add_option("--size", o->size, "Image size WIDTHxHEIGHT in pixels")->capture_default_str();
  app.add_option("--camera", o->camera, "Camera EX,EY,EZ/TX,TY,TZ[/UX,UY,UZ] (eye/target/up; default: framed automatically)");
  app.add_option("--out", o->out, "Output: .png (one image), .gif or .mp4 (animation)")->required();
  return [o, time, fps, duration]() {
    const std::string ext = file_extension(o->out);
    if (ext != ".png" && ext != ".gif" && ext != ".mp4")
      throw InputError(o->out, "--out", "unknown extension \"" + ext + "\": render writes .png, .gif or .mp4");
    const bool still = ext == ".png";
    if (still && (fps->count() || duration->count()))
      throw InputError(o->out, "--fps", "a .png is one image: give --time, or write a .gif or .mp4");
    if (!std::isfinite(o->time)) throw InputError("", "--time", "must be a finite number of seconds");
    const auto [width, height] = render::parse_image_size(o->size);
    render::Camera user_camera;
    if (!o->camera.empty()) user_camera = render::parse_camera(o->camera);
    PoseOptions pose;
    pose.skinning = o->skinning;
    if (!still) {
      if (const std::string why = render::ffmpeg_problem(); !why.empty())
        throw InputError(o->out, "--out", "cannot write video: " + why);
    }
    check_writable(o->out);

    const Scene scene = load_scene(o->file, o->load);
    const Clip* clip = nullptr;
    if (!o->clip.empty()) clip = &scene.clips[scene.find_clip(o->clip)];
    else if (!scene.clips.empty()) clip = &scene.clips[0];
    MarkerTrajectories markers, solved;
    if (!o->solved_markers.empty() && o->markers.empty())
      throw InputError(o->solved_markers, "--solved-markers", "needs --markers (the measured markers to connect)");
    const double mpu = parse_length_unit(o->units, "--skeleton-units");
    char up = o->marker_up.empty() ? 0 : o->marker_up[0];
    if (!o->markers.empty()) markers = load_markers_in(o->markers, mpu, up, &up);
    if (!o->solved_markers.empty()) solved = load_markers_in(o->solved_markers, mpu, up);

    const double start = clip ? clip->start_time() : 0.0;
    const double clip_length = clip ? clip->duration() : 0.0;
    if (!still && !fps->count()) o->fps = ext == ".gif" ? 25 : 30;
    std::vector<float> times;
    if (still) times = {static_cast<float>(time->count() ? o->time : start)};
    else times = render::frame_times(start, o->duration >= 0 ? o->duration : clip_length, o->fps);

    render::SceneDrawOptions draw;
    draw.skeleton = o->skeleton || o->no_mesh;
    draw.cages = o->cages;
    draw.meshes = !o->no_mesh;
    // Frame the whole clip (sampled at 30 fps, at most 600 poses) so stills of one clip share a camera.
    std::vector<float> framing_times = times;
    if (clip && clip_length > 0) {
      const double rate = std::min(30.0, 600.0 / clip_length);
      framing_times = render::frame_times(start, clip_length, rate);
      framing_times.push_back(static_cast<float>(start + clip_length));
      framing_times.insert(framing_times.end(), times.begin(), times.end());
    }
    render::Bounds3 box = render::animation_bounds(scene, clip, framing_times, pose, draw);
    if (!markers.names.empty())
      for (float t : framing_times) {
        const render::MarkerFrame mf = markers_at(markers, t - start);
        for (size_t k = 0; k < mf.positions.size(); ++k)
          if (mf.valid[k]) box.add(mf.positions[k]);
      }
    if (box.empty()) throw InputError(o->file, "", "nothing to draw: the scene has no meshes and no nodes");

    render::RenderSettings settings;
    settings.width = width;
    settings.height = height;
    settings.camera = o->camera.empty() ? render::frame_bounds(box, float(width) / float(height)) : user_camera;
    settings.ground = render::ground_for_bounds(box);
    settings.draw_ground = !o->no_ground;
    settings.wireframe = o->wireframe;

    render::Renderer renderer;
    PoseWorkspace ws;
    PosedScene posed;
    pose.meshes = draw.meshes;
    auto render_at = [&](size_t k) {
      pose_scene(scene, clip, times[k], pose, ws, posed);
      render::FrameContent content = render::scene_frame(scene, posed, draw);
      if (!markers.names.empty()) {
        content.markers = markers_at(markers, times[k] - start);
        attach_solved(content.markers, solved, times[k] - start);
      }
      if (!o->no_caption)
        content.caption = render::frame_caption(clip ? clip->name : "", int(k) + 1, int(times.size()), times[k]);
      return renderer.render(content, settings);
    };

    const bool tty = isatty(fileno(stderr));
    if (still) {
      render::save_png(render_at(0), o->out);
      std::printf("wrote %s (%dx%d, t = %.3f s)\n", o->out.c_str(), width, height, times[0]);
      return 0;
    }
    render::VideoWriter video(o->out, width, height, o->fps);
    for (size_t k = 0; k < times.size(); ++k) {
      video.add_frame(render_at(k));
      progress(int(k) + 1, int(times.size()), tty);
    }
    video.finish();
    std::printf("wrote %s (%zu frames, %dx%d, %g fps)\n", o->out.c_str(), times.size(), width, height, o->fps);
    return 0;
  };
}

}  // namespace animkit::cli
