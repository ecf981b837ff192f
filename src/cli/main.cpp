// animkit: the command-line front end. Exit codes: 0 ok, 1 error (bad input, I/O), 2 usage.
#include <cstdio>
#include <map>

#include "animkit/core/error.h"
#include "cli_common.h"

int main(int argc, char** argv) {
  CLI::App app{"animkit: keyframes, skeletons, skinning and glTF from the command line"};
  app.set_version_flag("--version", "animkit 0.1.0");
  app.require_subcommand(1);
  std::map<CLI::App*, animkit::cli::Runner> runners;
  auto add = [&](const char* name, const char* help, animkit::cli::Runner (*fn)(CLI::App&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    runners[sub] = fn(*sub);
  };
  add("info", "Describe a scene file: nodes, joints, clips, meshes", animkit::cli::add_info);
  add("pose", "Pose a file at a time of a clip; print JSON and/or write OBJ", animkit::cli::add_pose);
  add("convert", "Convert between BVH and glTF (.glb/.gltf); resample, trim, rescale, change up axis",
      animkit::cli::add_convert);
  add("cage", "Deform an OBJ mesh with a cage (mean value or Green coordinates)", animkit::cli::add_cage);
  add("ik", "Inverse kinematics: pose a file's skeleton so joints reach targets; print JSON, write BVH/glTF/OBJ",
      animkit::cli::add_ik);
  add("solve", "Motion capture: solve a skeleton's motion from marker trajectories (C3D/TRC)", animkit::cli::add_solve);
  add("demo", "Generate the built-in rigged, animated character (.glb + posed .obj)", animkit::cli::add_demo);
  add("render", "Draw a scene (one image, GIF or MP4) without a display", animkit::cli::add_render);
  add("plot", "Plot curves as SVG/PNG: interpolants through knots, or a clip's tracks of a joint", animkit::cli::add_plot);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) return run();
  } catch (const animkit::InputError& e) {
    std::fprintf(stderr, "animkit: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "animkit: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
