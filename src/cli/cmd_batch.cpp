// animkit batch VERB --inputs GLOB|MANIFEST --out DIR [...]: the batch runner is the Python
// package's (animkit.batch, on Dask distributed); this verb hands its arguments, untouched, to
// `python3 -m animkit.batch` with the package this executable was built or installed with on
// PYTHONPATH and this executable as the one the workers run.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "animkit/core/error.h"
#include "cli_common.h"

namespace animkit::cli {

Runner add_batch(CLI::App& app) {
  // Every argument, --help included, is the runner's: it parses and documents them.
  app.prefix_command();
  app.set_help_flag();
  app.allow_extras();
  return [&app]() -> int {
#ifndef ANIMKIT_PYTHON_EXECUTABLE
    throw EnvironmentError("", "animkit batch needs the Python package: build with -DANIMKIT_PYTHON=ON");
#else
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path exe = fs::canonical("/proc/self/exe", ec);
    if (ec) throw EnvironmentError("", "cannot find this executable (/proc/self/exe)");
    // The build tree's package when this is the build tree's executable, else the installed one.
    fs::path pkg = fs::path(ANIMKIT_PYTHON_BUILD_DIR);
    if (!fs::exists(pkg / "animkit" / "batch.py", ec) ||
        fs::canonical(exe.parent_path(), ec) != fs::canonical(fs::path(ANIMKIT_PYTHON_BUILD_DIR).parent_path(), ec))
      pkg = exe.parent_path() / ANIMKIT_PYTHON_FROM_BIN;
    if (!fs::exists(pkg / "animkit" / "batch.py", ec))
      throw EnvironmentError(pkg.string(), "the animkit Python package is not there (cmake --install installs it)");
    std::string path = pkg.string();
    if (const char* old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
    setenv("PYTHONPATH", path.c_str(), 1);
    setenv("ANIMKIT_CLI", exe.c_str(), 1);
    std::vector<std::string> args = {ANIMKIT_PYTHON_EXECUTABLE, "-m", "animkit.batch"};
    for (const std::string& a : app.remaining()) args.push_back(a);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    execv(argv[0], argv.data());
    throw EnvironmentError(ANIMKIT_PYTHON_EXECUTABLE, "cannot run the Python interpreter");
#endif
  };
}

}  // namespace animkit::cli
