// animkit demo [--out DIR]  (filled in with the procedural character)
#include "cli_common.h"

namespace animkit::cli {
Runner add_demo(CLI::App& app) {
  auto out = std::make_shared<std::string>("demo-out");
  app.add_option("--out", *out, "Output directory");
  return [out]() { return 1; };
}
}  // namespace animkit::cli
