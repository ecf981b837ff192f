// animkit: the command-line front end. Exit codes: 0 ok, 1 error (bad input, I/O), 2 usage.
#include <cstdio>
#include <map>
#include <new>
#include <system_error>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/version.h"
#include "cli_common.h"

int main(int argc, char** argv) {
  CLI::App app{"animkit: keyframes, skeletons, skinning and glTF from the command line"};
  app.set_version_flag("--version", std::string("animkit ") + animkit::version_string);
  app.require_subcommand(1);
  std::map<CLI::App*, animkit::cli::Runner> runners;
  auto add = [&](const char* name, const char* help, animkit::cli::Runner (*fn)(CLI::App&)) {
    CLI::App* sub = app.add_subcommand(name, help);
    runners[sub] = fn(*sub);
  };
  add("info", "Describe a scene file: nodes, joints, clips, meshes", animkit::cli::add_info);
  add("pose", "Pose a file at a time of a clip; print JSON and/or write OBJ", animkit::cli::add_pose);
  add("convert",
      "Convert to BVH or glTF (.glb/.gltf) from those, ASF/AMC or OpenSim; resample, trim, rescale, change up axis",
      animkit::cli::add_convert);
  add("cage", "Deform an OBJ mesh with a cage (mean value or Green coordinates)", animkit::cli::add_cage);
  add("ik", "Inverse kinematics: pose a file's skeleton so joints reach targets; print JSON, write BVH/glTF/OBJ",
      animkit::cli::add_ik);
  add("solve", "Motion capture: solve a skeleton's motion from marker trajectories (C3D/TRC)", animkit::cli::add_solve);
  add("retarget", "Play one skeleton's motion on another character (BVH, glTF, ASF/AMC), bone directions carried over",
      animkit::cli::add_retarget);
  add("blend", "Bake clips blended as layers (weights, masks, additive) into a new clip", animkit::cli::add_blend);
  add("simulate", "Bake a character's spring bones (VRMC_springBone: hair, tails) into a clip", animkit::cli::add_simulate);
  add("springs", "Edit a character's spring bones (add a chain with its colliders)", animkit::cli::add_springs);
  add("constrain", "Give a character's nodes aim, roll or rotation constraints (VRMC_node_constraint)",
      animkit::cli::add_constrain);
  add("demo", "Generate the built-in rigged, animated character (.glb + posed .obj)", animkit::cli::add_demo);
  add("render", "Draw a scene (one image, GIF or MP4) without a display", animkit::cli::add_render);
  add("plot", "Plot curves as SVG/PNG: interpolants through knots, or a clip's tracks of a joint",
      animkit::cli::add_plot);
  add("batch", "Run a verb over a whole dataset on Dask distributed (a local cluster by default); needs the Python package",
      animkit::cli::add_batch);
  animkit::cli::require_finite_options(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "animkit: error: %s\n", e.what());
    std::fprintf(stderr, "Run with --help for more information.\n");
    return 2;
  }
  // Every output of the verb is staged and appears only when the verb succeeds (all or none).
  animkit::OutputTransaction outputs;
  try {
    for (auto& [sub, run] : runners)
      if (sub->parsed()) {
        const int code = run();
        if (code == 0) outputs.commit();
        std::fflush(stdout);
        return code;
      }
  } catch (const animkit::InputError& e) {
    std::fprintf(stderr, "animkit: error: %s\n", e.what());
    return 1;
  } catch (const animkit::EnvironmentError& e) {
    std::fprintf(stderr, "animkit: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "animkit: error: out of memory (the input is larger than this machine can hold)\n");
    return 1;
  } catch (const std::system_error& e) {
    std::fprintf(stderr, "animkit: error: system error: %s\n", e.code().message().c_str());
    return 1;
  } catch (const std::exception&) {
    // Raw library texts ("vector::reserve", "[json.exception...]") mean nothing to a user; a
    // reader that lets one through has a bug.
    std::fprintf(stderr, "animkit: error: internal error (an unexpected exception; please report the input)\n");
    return 1;
  }
  return 2;
}
