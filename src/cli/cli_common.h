#pragma once
// Shared pieces of the animkit command-line verbs.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "animkit/deform/skinning.h"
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

/// Metres per unit from "m", "cm", "mm", "in" or a positive number; InputError naming
/// `option` otherwise.
double parse_length_unit(const std::string& text, const std::string& option);

/// `--skinning lbs|dqs|rigid` on every verb that poses a mesh; the choice lands in `*method`
/// (default linear blend).
void add_skinning_option(CLI::App& app, SkinningMethod* method);

/// Mat4 as 16 numbers, column-major.
nlohmann::ordered_json matrix_json(const Mat4& m);

}  // namespace animkit::cli
