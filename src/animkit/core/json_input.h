#pragma once
// JSON input with the structure limits (private; header-only, for the modules that read JSON
// documents with nlohmann-json: io's marker sets and IK chains, retarget's bone maps). A
// crafted document is an InputError naming the file and the byte offset, never an exception
// of the parser's own.
#include <nlohmann/json.hpp>
#include <string>

#include "animkit/core/error.h"
#include "animkit/core/limits.h"
#include "animkit/core/text.h"

namespace animkit::detail {

/// `size` bytes of JSON text parsed, after limits::check_json_structure (nesting, sizes).
inline nlohmann::json parse_json_document(const unsigned char* bytes, size_t size, const std::string& file) {
  limits::check_json_structure(bytes, size, file);
  try {
    return nlohmann::json::parse(bytes, bytes + size);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file, "byte " + std::to_string(e.byte), "not valid JSON: " + user_message(e.what()));
  } catch (const nlohmann::json::exception& e) {  // e.g. a number beyond double's range
    throw InputError(file, "JSON", user_message(e.what()));
  }
}

inline nlohmann::json parse_json_document(const std::string& text, const std::string& file) {
  return parse_json_document(reinterpret_cast<const unsigned char*>(text.data()), text.size(), file);
}

}  // namespace animkit::detail
