// animkit._animkit: the compiled half of the Python package (python/animkit/__init__.py is the
// other). Errors become animkit.InputError (a ValueError carrying file, place and problem) and
// animkit.EnvironmentFailure; warnings, from whichever thread gave them, become Python warnings
// of category animkit.AnimkitWarning at the end of the call.
#include <mutex>

#include "animkit/core/error.h"
#include "animkit/core/version.h"
#include "animkit/skeleton/skeleton.h"
#include "common.h"

namespace animkit::python {
namespace {
std::mutex warnings_mutex;
std::vector<std::string> pending_warnings;
PyObject* input_error_type = nullptr;
PyObject* environment_error_type = nullptr;
PyObject* warning_type = nullptr;

void raise_with_fields(PyObject* type, const std::string& message, const std::string& file, const std::string& place,
                       const std::string& problem) {
  py::object exc = py::reinterpret_steal<py::object>(PyObject_CallFunction(type, "s", message.c_str()));
  if (!exc) return;  // the call set its own error
  exc.attr("file") = file;
  exc.attr("place") = place;
  exc.attr("problem") = problem;
  PyErr_SetObject(type, exc.ptr());
}
}  // namespace

void check_signals() {
  if (PyErr_CheckSignals() != 0) throw Interrupted{};
}

void flush_warnings() {
  std::vector<std::string> w;
  {
    std::lock_guard<std::mutex> lock(warnings_mutex);
    w.swap(pending_warnings);
  }
  for (const std::string& message : w)
    if (PyErr_WarnEx(warning_type, message.c_str(), 1) != 0) throw py::error_already_set();
}

SkinningMethod parse_skinning(const std::string& s) {
  if (s == "lbs") return SkinningMethod::Linear;
  if (s == "dqs") return SkinningMethod::DualQuaternion;
  if (s == "rigid") return SkinningMethod::Rigid;
  throw py::value_error("skinning must be \"lbs\", \"dqs\" or \"rigid\", not \"" + s + "\"");
}

const Clip* find_clip(const Scene& scene, const py::object& clip) {
  if (clip.is_none()) return scene.clips.empty() ? nullptr : &scene.clips[0];
  if (py::isinstance<py::int_>(clip)) {
    const long i = clip.cast<long>();
    if (i < 0 || i >= static_cast<long>(scene.clips.size()))
      throw InputError(scene.source, "clip", "no clip " + std::to_string(i) + " (the file has " +
                                                 std::to_string(scene.clips.size()) + ")");
    return &scene.clips[static_cast<size_t>(i)];
  }
  return &scene.clips[scene.find_clip(clip.cast<std::string>())];
}

py::array_t<float> matrices_array(const Mat4* m, size_t n) {
  py::array_t<float> out({static_cast<py::ssize_t>(n), py::ssize_t(4), py::ssize_t(4)});
  float* p = out.mutable_data();
  for (size_t i = 0; i < n; ++i, p += 16)
    store_row_major(p, m[i]);
  return out;
}

}  // namespace animkit::python

PYBIND11_MODULE(_animkit, m) {
  using namespace animkit::python;
  m.doc() = "animkit: keyframes, skeletons, skinning, IK, motion capture and rendering over numpy arrays";
  m.attr("__version__") = animkit::version_string;

  input_error_type = PyErr_NewExceptionWithDoc(
      "animkit.InputError", "A bad input: `file`, `place` (JSON path, line, byte offset, argument) and `problem`.",
      PyExc_ValueError, nullptr);
  environment_error_type = PyErr_NewExceptionWithDoc(
      "animkit.EnvironmentFailure", "The machine, not the input: no OpenGL context, ffmpeg missing or failing.",
      PyExc_RuntimeError, nullptr);
  warning_type = PyErr_NewExceptionWithDoc("animkit.AnimkitWarning", "A warning from animkit (e.g. data dropped).",
                                           PyExc_UserWarning, nullptr);
  m.attr("InputError") = py::handle(input_error_type);
  m.attr("EnvironmentFailure") = py::handle(environment_error_type);
  m.attr("AnimkitWarning") = py::handle(warning_type);

  // One handler for the life of the process: Python calls may run concurrently (the GIL is
  // released), so no call opens a scope of its own; each drains what was queued.
  static auto* handler = new animkit::ScopedWarningHandler([](const std::string& message) {
    std::lock_guard<std::mutex> lock(warnings_mutex);
    pending_warnings.push_back(message);
  });
  (void)handler;

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted&) {
      if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
    } catch (const animkit::InputError& e) {
      try {
        flush_warnings();
      } catch (const py::error_already_set& w) {
        PyErr_Clear();
      }
      raise_with_fields(input_error_type, e.what(), e.file(), e.where(), e.problem());
    } catch (const animkit::EnvironmentError& e) {
      raise_with_fields(environment_error_type, e.what(), e.file(), "", e.problem());
    }
  });

  m.def("build_info", [] {
    py::dict d;
    d["version"] = animkit::version_string;
    d["sampler_avx512"] = animkit::detail::sampler_uses_avx512();
    d["fk_avx512"] = animkit::detail::fk_uses_avx512();
    return d;
  }, "The version and the kernels this CPU runs (the dispatched targets)");

  bind_scene(m);
  bind_ik(m);
  bind_mocap(m);
  bind_render(m);
}
