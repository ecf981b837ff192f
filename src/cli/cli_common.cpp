// Pieces shared by the animkit verbs: option helpers, the JSON output gate.
#include <charconv>
#include <cmath>
#include <cstdio>

#include "animkit/core/error.h"
#include "animkit/core/text.h"
#include "animkit/io/markers.h"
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

void add_skinning_option(CLI::App& app, SkinningMethod* method) {
  *method = SkinningMethod::Linear;
  app.add_option_function<std::string>(
         "--skinning",
         [method](const std::string& s) {
           *method = s == "dqs" ? SkinningMethod::DualQuaternion : s == "rigid" ? SkinningMethod::Rigid : SkinningMethod::Linear;
         },
         "lbs (linear blend, default), dqs (dual quaternion) or rigid (heaviest joint)")
      ->check(CLI::IsMember({"lbs", "dqs", "rigid"}));
}

nlohmann::ordered_json matrix_json(const Mat4& m) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (int k = 0; k < 16; ++k) a.push_back(m.data()[k]);
  return a;
}

void add_load_options(CLI::App& app, LoadOptions* options) {
  app.add_flag("--allow-external-uris", options->gltf.allow_external_uris,
               "Let a glTF read buffers outside the folder that holds it (trusted files only; nothing is ever fetched "
               "from a network)");
}

namespace {

// The first number in `j` that is not finite, as a JSON path ("nodes[3].world[12]"), or "".
std::string first_non_finite(const nlohmann::ordered_json& j, const std::string& path) {
  if (j.is_number_float()) return std::isfinite(j.get<double>()) ? "" : (path.empty() ? "(value)" : path);
  if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i)
      if (std::string p = first_non_finite(j[i], path + "[" + std::to_string(i) + "]"); !p.empty()) return p;
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (std::string p = first_non_finite(it.value(), path.empty() ? it.key() : path + "." + it.key()); !p.empty()) return p;
  }
  return "";
}

}  // namespace

std::string json_text(const nlohmann::ordered_json& j, int indent, const std::string& source) {
  if (const std::string where = first_non_finite(j, ""); !where.empty())
    throw InputError(source, where, "the result is not finite (the input's numbers overflow); nothing was written");
  // Names are UTF-8 by the readers' rule; anything else is replaced rather than aborting.
  return j.dump(indent, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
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
        if (ec == std::errc() && p == s.data() + s.size() && !std::isfinite(v)) return "must be a finite number, not " + s;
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

}  // namespace animkit::cli
