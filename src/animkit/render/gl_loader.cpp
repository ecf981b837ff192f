#include "gl_loader.h"

#include <dlfcn.h>

#include <mutex>
#include <string>

#include "animkit/core/error.h"

namespace animkit::render::gl {

#define ANIMKIT_GL_DEFINE(name) decltype(&::name) name = nullptr;
ANIMKIT_GL_FUNCTIONS(ANIMKIT_GL_DEFINE)
#undef ANIMKIT_GL_DEFINE

void load() {
  static std::once_flag once;
  static std::string problem;
  std::call_once(once, [] {
    // Debian's libosmesa6 (the soname), then the development symlink.
    void* lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
    if (!lib) lib = dlopen("libOSMesa.so", RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
      const char* why = dlerror();
      problem = std::string("render: cannot load Mesa's OSMesa (libOSMesa.so.8, Debian libosmesa6): ") +
                (why ? why : "not found");
      return;
    }
#define ANIMKIT_GL_RESOLVE(fn)                                       \
  fn = reinterpret_cast<decltype(fn)>(dlsym(lib, #fn));              \
  if (!fn) {                                                         \
    problem = "render: libOSMesa has no " #fn " (OpenGL 3.3 needed)"; \
    return;                                                          \
  }
    ANIMKIT_GL_FUNCTIONS(ANIMKIT_GL_RESOLVE)
#undef ANIMKIT_GL_RESOLVE
  });
  if (!problem.empty()) throw EnvironmentError("", problem);
}

}  // namespace animkit::render::gl
