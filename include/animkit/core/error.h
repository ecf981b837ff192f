#pragma once
// Errors that reach a user: every one names the file, the place in it and what is wrong.
#include <functional>
#include <memory>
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

/// A failure of the environment, not of the input: no offscreen OpenGL context, an OpenGL
/// error, ffmpeg missing or failing, an encoder refusing. `file` is the output concerned (may
/// be empty). what() gives "file: problem".
class EnvironmentError : public std::runtime_error {
 public:
  EnvironmentError(std::string file, std::string problem);
  const std::string& file() const { return file_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, problem_;
};

/// Where warnings go (a message without the "warning: " prefix).
using WarningHandler = std::function<void(const std::string& message)>;

/// Routes warn() — from every thread — to `handler` while it lives; scopes nest (the previous
/// handler returns when one ends). Without a scope, warnings print "warning: …" on stderr.
/// Scopes are meant to be opened and closed by one controlling thread (a CLI verb, a test, a
/// Python call), not concurrently by several.
class ScopedWarningHandler {
 public:
  explicit ScopedWarningHandler(WarningHandler handler);
  ~ScopedWarningHandler();
  ScopedWarningHandler(const ScopedWarningHandler&) = delete;
  ScopedWarningHandler& operator=(const ScopedWarningHandler&) = delete;

 private:
  std::shared_ptr<const WarningHandler> previous_;
};

void warn(const std::string& message);

}  // namespace animkit
