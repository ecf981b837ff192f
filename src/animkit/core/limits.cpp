#include "animkit/core/limits.h"

#include "animkit/core/error.h"

namespace animkit::limits {

void check_json_structure(const unsigned char* p, size_t n, const std::string& file) {
  int depth = 0;
  size_t values = 0;
  bool in_value = false;  // inside a number or literal token
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = p[i];
    if (c == '"') {
      ++values;
      in_value = false;
      for (++i; i < n && p[i] != '"'; ++i)
        if (p[i] == '\\') ++i;
    } else if (c == '[' || c == '{') {
      ++values;
      in_value = false;
      if (++depth > kMaxJsonDepth)
        throw InputError(file, "byte " + std::to_string(i),
                         "JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels (animkit's limit)");
    } else if (c == ']' || c == '}') {
      --depth;
      in_value = false;
    } else if (c == ',' || c == ':' || c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      in_value = false;
    } else if (!in_value) {
      in_value = true;
      ++values;
    }
    if (values > kMaxJsonValues)
      throw InputError(file, "byte " + std::to_string(i),
                       "JSON holds more than " + std::to_string(kMaxJsonValues) + " values (animkit's limit)");
  }
}

}  // namespace animkit::limits
