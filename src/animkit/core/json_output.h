#pragma once
// JSON output that keeps the finite-number rule (private; header-only, for the modules that use
// nlohmann-json: io, mocap, the CLI). Exit 0 means every number written is finite, so a result
// with a NaN or an infinity is an error naming the source and the JSON path, never `null`.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "animkit/core/error.h"

namespace animkit::detail {

/// The JSON path of the first non-finite number in j ("" if none).
template <class Json>
std::string first_non_finite(const Json& j, const std::string& path = "") {
  if (j.is_number_float()) return std::isfinite(j.template get<double>()) ? "" : (path.empty() ? "(value)" : path);
  if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i)
      if (std::string p = first_non_finite(j[i], path + "[" + std::to_string(i) + "]"); !p.empty()) return p;
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (std::string p = first_non_finite(it.value(), path.empty() ? it.key() : path + "." + it.key()); !p.empty())
        return p;
  }
  return "";
}

/// j's text after checking that every number is finite (InputError naming `source` and the
/// path otherwise); strings that are not UTF-8 are replaced, never an abort.
template <class Json>
std::string finite_json_text(const Json& j, int indent, const std::string& source) {
  if (const std::string where = first_non_finite(j); !where.empty())
    throw InputError(source, where, "the result is not finite (the input's numbers overflow); nothing was written");
  return j.dump(indent, ' ', false, Json::error_handler_t::replace);
}

}  // namespace animkit::detail
