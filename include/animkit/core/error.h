#pragma once
// Errors that reach a user: every one names the file, the place in it and what is wrong.
#include <stdexcept>
#include <string>

namespace animkit {

/// An input error: `file` (may be empty for in-memory data), `where` (a JSON path such as
/// "animations[0].samplers[1].input", a line number "line 12" or a byte offset "byte 40"),
/// and `what` the problem. what() gives "file: where: what".
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string where, std::string problem);
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, where_, problem_;
};

/// Warnings go through one sink so the CLI can route them (stderr) and tests can capture them.
using WarningSink = void (*)(const std::string& message);
void set_warning_sink(WarningSink sink);  // nullptr restores the default (stderr)
void warn(const std::string& message);

}  // namespace animkit
