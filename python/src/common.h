#pragma once
// Shared by the binding files: errors and warnings into Python's, numpy views and copies, and
// the option names the CLI uses.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "animkit/clips/clip.h"
#include "animkit/core/markers.h"
#include "animkit/deform/skinning.h"
#include "animkit/scene/scene.h"

namespace animkit::python {
namespace py = pybind11;

/// Python owns scenes through shared pointers, so arrays viewing a scene keep it alive.
using ScenePtr = std::shared_ptr<Scene>;
using MarkersPtr = std::shared_ptr<MarkerTrajectories>;

/// Thrown (from the calling thread, e.g. a progress callback) when Python has a pending signal:
/// the call unwinds and KeyboardInterrupt is raised once the GIL is back.
struct Interrupted {};
/// Raises the pending Python exception (the signal's) if `check` finds one; called with the GIL.
void check_signals();

/// "lbs", "dqs", "rigid" → SkinningMethod; ValueError otherwise.
SkinningMethod parse_skinning(const std::string& s);
/// A clip by name or index, or the first clip (nullptr if the scene has none) for None.
const Clip* find_clip(const Scene& scene, const py::object& clip);

/// A read-only numpy view of `data` with the given shape and byte strides, kept alive by `owner`.
template <class T>
py::array_t<T> view(const T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                    py::handle owner) {
  py::array_t<T> a(std::move(shape), std::move(strides), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
/// Writes a column-major 4×4 matrix as 16 row-major floats.
inline void store_row_major(float* dst, const Mat4& m) {
  Eigen::Map<Eigen::Matrix<float, 4, 4, Eigen::RowMajor>> out(dst);
  out = m;
}
/// Copies 4×4 column-major matrices into an (n, 4, 4) row-major array (m[i][r][c] = M(r, c)).
py::array_t<float> matrices_array(const Mat4* m, size_t n);
/// Emits the warnings animkit gave (from any thread) since the last call as Python warnings.
void flush_warnings();

void bind_scene(py::module_& m);
void bind_ik(py::module_& m);
void bind_mocap(py::module_& m);
void bind_render(py::module_& m);
}  // namespace animkit::python
