#include "animkit/core/error.h"

#include <atomic>
#include <cstdio>

namespace animkit {

static std::string compose(const std::string& file, const std::string& where, const std::string& what) {
  std::string s;
  if (!file.empty()) s += file + ": ";
  if (!where.empty()) s += where + ": ";
  return s + what;
}

InputError::InputError(std::string file, std::string where, std::string problem)
    : std::runtime_error(compose(file, where, problem)),
      file_(std::move(file)), where_(std::move(where)), problem_(std::move(problem)) {}

static void stderr_sink(const std::string& message) { std::fprintf(stderr, "warning: %s\n", message.c_str()); }
static std::atomic<WarningSink> g_sink{&stderr_sink};

void set_warning_sink(WarningSink sink) { g_sink.store(sink ? sink : &stderr_sink); }
void warn(const std::string& message) { g_sink.load()(message); }

}  // namespace animkit
