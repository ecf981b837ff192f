#include "animkit/core/error.h"

#include <cstdio>
#include <mutex>
#include <utility>

namespace animkit {

static std::string compose(const std::string& file, const std::string& where, const std::string& what) {
  std::string s;
  if (!file.empty()) s += file + ": ";
  if (!where.empty()) s += where + ": ";
  return s + what;
}

InputError::InputError(std::string file, std::string where, std::string problem)
    : std::runtime_error(compose(file, where, problem)),
      file_(std::move(file)),
      where_(std::move(where)),
      problem_(std::move(problem)) {}

EnvironmentError::EnvironmentError(std::string file, std::string problem)
    : std::runtime_error(compose(file, "", problem)), file_(std::move(file)), problem_(std::move(problem)) {}

namespace {
std::mutex g_mutex;
std::shared_ptr<const WarningHandler> g_handler;  // null: stderr
}  // namespace

ScopedWarningHandler::ScopedWarningHandler(WarningHandler handler) {
  auto next = std::make_shared<const WarningHandler>(std::move(handler));
  const std::lock_guard<std::mutex> lock(g_mutex);
  previous_ = std::exchange(g_handler, std::move(next));
}

ScopedWarningHandler::~ScopedWarningHandler() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  g_handler = std::move(previous_);
}

void warn(const std::string& message) {
  std::shared_ptr<const WarningHandler> h;
  {
    const std::lock_guard<std::mutex> lock(g_mutex);
    h = g_handler;
  }
  if (h && *h)
    (*h)(message);
  else
    std::fprintf(stderr, "warning: %s\n", message.c_str());
}

}  // namespace animkit
