#pragma once
// Shared pieces of the animkit command-line verbs.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "animkit/deform/skinning.h"
#include "animkit/io/load.h"
#include "animkit/blend/layers.h"
#include "animkit/scene/scene.h"

namespace animkit::cli {

/// Each verb registers its options on a subcommand and returns the function that runs it
/// (returning the process exit code: 0 ok, 1 error; usage errors are CLI11's, exit 2).
using Runner = std::function<int()>;

Runner add_info(CLI::App& app);
Runner add_pose(CLI::App& app);
Runner add_demo(CLI::App& app);
Runner add_convert(CLI::App& app);
Runner add_ik(CLI::App& app);
Runner add_cage(CLI::App& app);
Runner add_render(CLI::App& app);
Runner add_plot(CLI::App& app);
Runner add_solve(CLI::App& app);
Runner add_batch(CLI::App& app);
Runner add_retarget(CLI::App& app);
Runner add_blend(CLI::App& app);
Runner add_simulate(CLI::App& app);
Runner add_springs(CLI::App& app);
Runner add_constrain(CLI::App& app);

/// `--layer`, `--rotation` and `--threshold` (blend, pose, render): clips blended as layers.
struct LayerOptions {
  std::vector<std::string> layers;
  std::string rotation = "nlerp";
  double threshold = 0.1;
};
void add_layer_options(CLI::App& app, LayerOptions* options);
/// The layers parsed against `scene` and prepared (InputError naming --layer otherwise).
std::unique_ptr<blend::LayerBlend> make_layer_blend(const Scene& scene, const LayerOptions& options);

/// The index of the node named `name`; InputError naming `option` with the closest names.
int node_named(const Scene& scene, const std::string& name, const std::string& option);

/// InputError unless `out` ends in .glb, .gltf or .vrm (the verbs that write springs and constraints).
void require_gltf_out(const std::string& out);

/// What pose and render show of a scene with springs (unless --no-springs): `clip` (or the
/// rest pose) with the springs simulated from its start for `duration` seconds at `fps`, baked
/// into `storage`; `clip` itself when the scene has no springs or `off` is set.
/// `loop`: past its end the clip loops (else it holds its last pose).
const Clip* simulated_clip(const Scene& scene, const Clip* clip, double duration, double fps, bool off, Clip& storage,
                           bool loop = true);

/// Metres per unit from "m", "cm", "mm", "in" or a positive number; InputError naming
/// `option` otherwise.
double parse_length_unit(const std::string& text, const std::string& option);

/// "FIRST:LAST" (0-based, inclusive); InputError naming `option` otherwise.
std::pair<int, int> parse_frame_range(const std::string& text, const std::string& option);

/// A progress callback (stage, done, total) drawing a bar on stderr when it is a terminal, an
/// empty function otherwise.
std::function<void(const char*, int, int)> progress_bar(const char* unit);

/// Writes `text` to `path` atomically (within the command's output transaction).
void save_text(const std::string& path, const std::string& text);

/// `text` and a newline on stdout (JSON the library made and checked).
void print_text(const std::string& text);

/// `--skinning lbs|dqs|rigid` on every verb that poses a mesh; the choice lands in `*method`
/// (default linear blend).
void add_skinning_option(CLI::App& app, SkinningMethod* method);

/// `--allow-external-uris`, `--asf`, `--amc-fps` and (with `motion`) `--motion` on every verb
/// that loads a scene.
void add_load_options(CLI::App& app, LoadOptions* options, bool motion = true);

/// The JSON text of a result, after checking that every number in it is finite (else InputError
/// naming `source` and the JSON path: exit 0 means every number written is finite); strings
/// that are not UTF-8 are replaced, never an abort.
std::string json_text(const nlohmann::ordered_json& j, int indent, const std::string& source);
/// json_text() and a newline on stdout.
void print_json(const nlohmann::ordered_json& j, int indent, const std::string& source);

/// Every floating-point option of every verb refuses nan, inf and out-of-range numbers.
void require_finite_options(CLI::App& app);

/// Mat4 as 16 numbers, column-major.
nlohmann::ordered_json matrix_json(const Mat4& m);

}  // namespace animkit::cli
