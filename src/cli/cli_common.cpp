// Pieces shared by the animkit verbs: option helpers, the JSON output gate.
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/json_output.h"
#include "animkit/core/text.h"
#include "animkit/core/markers.h"
#include "cli_common.h"

namespace animkit::cli {

double parse_length_unit(const std::string& s, const std::string& option) {
  if (const double u = metres_per_unit(s); u > 0) return u;
  double v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || !(v > 0) || !std::isfinite(v))
    throw InputError("", option, "\"" + s + "\" is neither m, cm, mm, in nor a positive number of metres per unit");
  return v;
}

std::pair<int, int> parse_frame_range(const std::string& s, const std::string& option) {
  const size_t colon = s.find(':');
  int a = -1, b = -1;
  const char* p = s.data();
  if (colon == std::string::npos || std::from_chars(p, p + colon, a).ec != std::errc() ||
      std::from_chars(p + colon + 1, p + s.size(), b).ec != std::errc() || a < 0 || b < a)
    throw InputError("", option, "\"" + s + "\" is not FIRST:LAST with 0 <= FIRST <= LAST");
  return {a, b};
}

std::function<void(const char*, int, int)> progress_bar(const char* unit) {
  if (!isatty(STDERR_FILENO)) return {};
  struct State {
    std::string stage;
    int fill = -1;
  };
  auto st = std::make_shared<State>();
  return [st, unit](const char* stage, int done, int total) {
    constexpr int width = 40;
    const int fill = total > 0 ? static_cast<int>(static_cast<long long>(width) * done / total) : width;
    if (st->stage == stage && fill == st->fill && done != total) return;  // redraw only when it changes
    st->stage = stage;
    st->fill = fill;
    std::fprintf(stderr, "\ranimkit: %s [%.*s%*s] %d/%d %s", stage, fill, "########################################",
                 width - fill, "", done, total, unit);
    if (done >= total) std::fprintf(stderr, "\n");
  };
}

void save_text(const std::string& path, const std::string& text) {
  write_file_atomic(path, [&](std::ostream& out) { out << text; });
}

void print_text(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fputc('\n', stdout);
}

void add_skinning_option(CLI::App& app, SkinningMethod* method) {
  *method = SkinningMethod::Linear;
  app.add_option_function<std::string>(
         "--skinning",
         [method](const std::string& s) {
           *method = s == "dqs"     ? SkinningMethod::DualQuaternion
                     : s == "rigid" ? SkinningMethod::Rigid
                                    : SkinningMethod::Linear;
         },
         "lbs (linear blend, default), dqs (dual quaternion) or rigid (heaviest joint)")
      ->check(CLI::IsMember({"lbs", "dqs", "rigid"}));
}

nlohmann::ordered_json matrix_json(const Mat4& m) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (int k = 0; k < 16; ++k) a.push_back(m.data()[k]);
  return a;
}

void add_load_options(CLI::App& app, LoadOptions* options, bool motion) {
  app.add_flag("--allow-external-uris", options->gltf.allow_external_uris,
               "Let a glTF read buffers outside the folder that holds it (trusted files only; nothing is ever fetched "
               "from a network)");
  app.add_option("--asf", options->asf,
                 "The Acclaim skeleton (.asf) of an .amc (default: beside it by CMU's naming, 01.asf for 01_01.amc)");
  app.add_option("--amc-fps", options->amc_fps, "Frame rate of an .amc, which holds none (default 120, CMU's)")
      ->check(CLI::Range(1e-3, 1e6));
  if (motion)
    app.add_option("--motion", options->motion,
                   "An OpenSim motion (.mot or .sto, the model's coordinates over time) driving an .osim model: its clip");
}

namespace {

// The first number in `j` that is not finite, as a JSON path ("nodes[3].world[12]"), or "".
}  // namespace

std::string json_text(const nlohmann::ordered_json& j, int indent, const std::string& source) {
  return detail::finite_json_text(j, indent, source);
}

void print_json(const nlohmann::ordered_json& j, int indent, const std::string& source) {
  const std::string text = json_text(j, indent, source);
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fputc('\n', stdout);
}

void require_finite_options(CLI::App& app) {
  const CLI::Validator finite(
      [](std::string& s) -> std::string {
        double v = 0;
        const char* b = s.data() + (!s.empty() && s[0] == '+');
        auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
        if (ec == std::errc() && p == s.data() + s.size() && !std::isfinite(v))
          return "must be a finite number, not " + s;
        if (ec == std::errc::result_out_of_range) return s + " is out of range";
        return {};
      },
      "FINITE", "finite");
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    for (CLI::Option* o : sub->get_options())
      if (o->get_type_name().find("FLOAT") != std::string::npos) o->check(finite);
    require_finite_options(*sub);
  }
}

void require_gltf_out(const std::string& out) {
  const std::string ext = file_extension(out);
  if (ext != ".gltf" && ext != ".glb" && ext != ".vrm")
    throw InputError(out, "--out", "unknown output type \"" + ext + "\" (springs are written in .glb, .gltf and .vrm)");
}

int node_named(const Scene& s, const std::string& name, const std::string& option) {
  for (size_t i = 0; i < s.nodes.size(); ++i)
    if (s.nodes[i].name == name) return static_cast<int>(i);
  std::vector<std::string> names;
  for (const Node& n : s.nodes) names.push_back(n.name);
  throw InputError(s.source, option, unknown_name_message("node", name, names));
}

}  // namespace animkit::cli
