// animkit render FILE [--clip C] [--time T | --fps F [--duration D]] [--skinning lbs|dqs|rigid]
//                [--bones] [--cage] [--markers M.(c3d|trc)] [--size WxH] [--camera E/T/U] --out OUT.(png|gif|mp4)
#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/markers.h"
#include "animkit/io/load.h"
#include "animkit/mocap/units.h"
#include "animkit/render/camera.h"
#include "animkit/render/clip_video.h"
#include "animkit/render/renderer.h"
#include "cli_common.h"

namespace animkit::cli {

Runner add_render(CLI::App& app) {
  struct Opts {
    SkinningMethod skinning = SkinningMethod::Linear;
    std::string file, clip, markers, solved_markers, marker_up, units, size = "640x480", camera, out;
    double time = 0, fps = 0, duration = -1;
    bool skeleton = false, cages = false, wireframe = false, no_ground = false, no_caption = false, no_mesh = false,
         labels = false, no_springs = false;
    std::string view, follow;
    LoadOptions load;
    LayerOptions layers;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("FILE", o->file,
                 "Scene file (.gltf, .glb, .bvh, .asf, .amc), or a marker take (.c3d, .trc) drawn alone as its markers")
      ->required();
  app.add_option("--clip", o->clip, "Clip name or index (default: the first clip, if any)");
  auto* time = app.add_option("--time", o->time, "Time in seconds of a single image (default: the clip's start)");
  auto* fps = app.add_option("--fps", o->fps, "Frames per second of a .gif/.mp4 (default 25 for GIF, 30 for MP4)");
  auto* duration = app.add_option("--duration", o->duration, "Seconds of animation (default: the clip's duration)");
  time->excludes(fps);
  time->excludes(duration);
  fps->excludes(time);
  duration->excludes(time);
  add_skinning_option(app, &o->skinning);
  app.add_flag("--bones", o->skeleton, "Draw the skeleton (bones and joints) over the meshes (solve's --skeleton names a file)");
  app.add_flag("--wireframe", o->wireframe, "Draw mesh edges over the shaded surface");
  app.add_flag("--cage", o->cages, "Draw the cages of cage rigs as their edges (hidden by default)");
  app.add_flag("--no-mesh", o->no_mesh, "Leave the meshes out (skeleton only)");
  app.add_flag("--no-ground", o->no_ground, "Leave out the ground grid");
  app.add_flag("--no-caption", o->no_caption, "Leave out the frame/time caption");
  app.add_option("--markers", o->markers, "Draw marker positions from a .c3d or .trc file (time 0 = its first frame)");
  app.add_option(
      "--solved-markers", o->solved_markers,
      "With --markers: draw a line from each marker to its solved position (a .trc from `solve --filled-markers`)");
  app.add_option("--skeleton-units", o->units,
                 "Scene length unit for the markers: m, cm, mm, in or metres per unit (default: what the scene's file "
                 "declares, else estimated from the markers' height against the skeleton's, and said)");
  app.add_option("--marker-up", o->marker_up,
                 "Up axis of the marker files: y or z (default: from the C3D, else the axis they stand tallest along)")
      ->check(CLI::IsMember({"y", "z"}));
  app.add_option("--size", o->size, "Image size WIDTHxHEIGHT in pixels")->capture_default_str();
  auto* camera = app.add_option("--camera", o->camera,
                                "Camera EX,EY,EZ/TX,TY,TZ[/UX,UY,UZ] (eye/target/up; default: framed automatically)");
  app.add_option("--view", o->view,
                 "Direction of the automatic camera: front, side, top or three-quarter (default)")
      ->check(CLI::IsMember({"front", "side", "top", "three-quarter"}))
      ->excludes(camera);
  app.add_option("--follow", o->follow,
                 "Move the automatic camera with this node (a name, or root) so that a travelling character stays "
                 "framed")
      ->excludes(camera);
  app.add_flag("--labels", o->labels, "Write each marker's name beside it (--markers, or a marker take)");
  app.add_option("--out", o->out, "Output: .png (one image), .gif or .mp4 (animation)")->required();
  add_layer_options(app, &o->layers);
  app.add_flag("--no-springs", o->no_springs,
               "Draw the clip as it is: no spring-bone simulation (by default a file with VRMC_springBone is simulated "
               "at the video's rate, or at 60 Hz up to a still's --time)");
  return [o, time, fps, duration]() {
    render::check_output(o->out);
    const bool still = file_extension(o->out) == ".png";
    if (still && (fps->count() || duration->count()))
      throw InputError(o->out, "--fps", "a .png is one image: give --time, or write a .gif or .mp4");
    if (!o->solved_markers.empty() && o->markers.empty())
      throw InputError(o->solved_markers, "--solved-markers", "needs --markers (the measured markers to connect)");
    render::ClipVideoOptions vo;
    std::tie(vo.width, vo.height) = render::parse_image_size(o->size);
    if (!o->camera.empty()) vo.camera = render::parse_camera(o->camera);
    vo.fps = fps->count() ? o->fps : file_extension(o->out) == ".gif" ? 25 : 30;
    if (duration->count()) vo.duration = o->duration;
    if (time->count()) {
      if (!(std::abs(o->time) <= std::numeric_limits<float>::max()))
        throw InputError("", "--time", "must be a finite number of seconds");
      vo.still_time = static_cast<float>(o->time);
    }
    vo.pose.skinning = o->skinning;
    vo.draw.skeleton = o->skeleton || o->no_mesh;
    vo.draw.cages = o->cages;
    vo.draw.meshes = !o->no_mesh;
    vo.ground = !o->no_ground;
    vo.caption = !o->no_caption;
    vo.wireframe = o->wireframe;
    vo.follow = o->follow;
    vo.marker_labels = o->labels;
    if (!o->view.empty()) vo.framing = render::view_preset(o->view);

    // A marker take alone: no scene, its markers in metres, the take's own length.
    const std::string ext = file_extension(o->file);
    const bool take = ext == ".c3d" || ext == ".trc";
    if (take && !o->markers.empty())
      throw InputError(o->file, "--markers", "FILE is already a marker take; --markers draws markers over a scene");
    if (take && !o->follow.empty()) throw InputError(o->file, "--follow", "a marker take has no nodes to follow");
    Scene empty;
    empty.source = o->file;
    const Scene scene = take ? empty : load_scene(o->file, o->load);
    const Clip* clip =
        o->clip.empty() ? (scene.clips.empty() ? nullptr : &scene.clips[0]) : &scene.clips[scene.find_clip(o->clip)];
    // Layers: the blend baked at the video's rate (or taken at the still's time) is the clip.
    Clip blended;
    if (!o->layers.layers.empty()) {
      if (take) throw InputError(o->file, "--layer", "a marker take has no clips to blend");
      if (!o->clip.empty()) throw InputError("", "--layer", "the layers are the motion: --clip does not apply");
      const auto blend = make_layer_blend(scene, o->layers);
      blended = still ? blend->snapshot(vo.still_time.value_or(0.0f), "blend")
                      : blend->bake(vo.fps, vo.duration.value_or(0.0), "blend");
      clip = &blended;
    }
    // Springs: simulated from the clip's start over what is drawn, baked into the clip drawn.
    Clip simulated;
    if (!take) {
      const double start = clip ? clip->start_time() : 0;
      const double length = still ? vo.still_time.value_or(0.0f) - start
                                  : vo.duration.value_or(clip ? clip->duration() : 0.0);
      clip = simulated_clip(scene, clip, length, still ? 60 : vo.fps, o->no_springs, simulated);
    }
    // Markers in the scene's units and Y-up frame (given, declared by the scene's file, or
    // estimated as solve does); the solved ones follow the measured ones' axes.
    MarkerTrajectories markers, solved;
    if (take) o->markers = o->file;
    if (!o->markers.empty()) {
      const MarkerTrajectories m = load_markers(o->markers, "--markers");
      const mocap::MarkerFrame frame =
          take ? mocap::MarkerFrame{1.0, !o->marker_up.empty() ? o->marker_up[0] : mocap::estimate_up_axis(m), "", ""}
               : mocap::resolve_marker_frame(scene.skeleton, m,
                                             o->units.empty() ? 0.0 : parse_length_unit(o->units, "--skeleton-units"),
                                             declared_metres_per_unit(o->file, o->load),
                                             o->marker_up.empty() ? 0 : o->marker_up[0], o->markers);
      const double mpu = frame.metres_per_unit;
      const char up = frame.up;
      markers = to_scene_frame(m, mpu, up);
      if (!o->solved_markers.empty()) solved = to_scene_frame(load_markers(o->solved_markers, "--markers"), mpu, up);
      vo.markers = &markers;
      if (!o->solved_markers.empty()) vo.solved_markers = &solved;
      if (take && !duration->count() && markers.frame_count() > 1 && markers.rate > 0)
        vo.duration = (markers.frame_count() - 1) / markers.rate;
    }
    const auto bar = progress_bar("frames");
    const int frames = render::write_clip_video(scene, clip, o->out, vo, [&](int done, int total) {
      if (bar && total > 1) bar("rendering", done, total);
    });
    if (still)
      std::printf("wrote %s (%dx%d, t = %.3f s)\n", o->out.c_str(), vo.width, vo.height,
                  vo.still_time.value_or(clip ? clip->start_time() : 0.0f));
    else
      std::printf("wrote %s (%d frames, %dx%d, %g fps)\n", o->out.c_str(), frames, vo.width, vo.height, vo.fps);
    return 0;
  };
}

}  // namespace animkit::cli
