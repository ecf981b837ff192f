// animkit.render (one framed image of a clip as an (H, W, 3) uint8 array) and animkit.plot (the
// CLI's figures: interpolants through knots, a node's tracks).
#include <pybind11/eigen.h>

#include "animkit/core/error.h"
#include "animkit/render/clip_video.h"
#include "animkit/render/plot.h"
#include "common.h"

namespace animkit::python {
namespace {

py::array_t<uint8_t> image_array(const render::Image& image) {
  py::array_t<uint8_t> a({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(3)});
  std::copy(image.rgb.begin(), image.rgb.end(), a.mutable_data());
  return a;
}

py::object figure_out(const render::Figure& figure, const py::object& path, int scale) {
  if (path.is_none()) {
    render::Image image;
    {
      py::gil_scoped_release release;
      image = render::rasterize(figure, scale);
    }
    return image_array(image);
  }
  const std::string p = py::str(path).cast<std::string>();
  py::gil_scoped_release release;
  render::save_figure(figure, p);
  return py::none();
}

}  // namespace

void bind_render(py::module_& m) {
  m.def(
      "render",
      [](const ScenePtr& s, const py::object& clip_arg, const py::object& time, std::pair<int, int> size,
         bool bones, bool ground, bool wireframe, bool caption, const std::string& skinning,
         const py::object& markers, const std::string& view, const std::string& follow) {
        const Clip* clip = find_clip(*s, clip_arg);
        render::ClipVideoOptions o;
        o.width = size.first;
        o.height = size.second;
        if (!time.is_none()) {
          const double t = time.cast<double>();
          if (!std::isfinite(t) || std::abs(t) > 3.4028234663852886e38)
            throw InputError("", "time", "must be a finite number of seconds");
          o.still_time = static_cast<float>(t);
        }
        o.draw.skeleton = bones;
        o.ground = ground;
        o.wireframe = wireframe;
        o.caption = caption;
        o.pose.skinning = parse_skinning(skinning);
        o.framing = render::view_preset(view, "view");
        o.follow = follow;
        if (!markers.is_none()) o.markers = &markers.cast<const MarkerTrajectories&>();
        render::Image image;
        {
          py::gil_scoped_release release;
          image = render::render_still(*s, clip, o);
        }
        flush_warnings();
        return image_array(image);
      },
      py::arg("scene"), py::arg("clip") = py::none(), py::arg("time") = py::none(), py::kw_only(),
      py::arg("size") = std::pair<int, int>(320, 240), py::arg("bones") = false, py::arg("ground") = true,
      py::arg("wireframe") = false, py::arg("caption") = true, py::arg("skinning") = "lbs",
      py::arg("markers") = py::none(), py::arg("view") = "three-quarter", py::arg("follow") = "",
      "One image (H, W, 3) uint8 of `clip` at `time` (default its start), framed on the whole clip as `animkit "
      "render --out X.png` frames it; markers in the scene's frame and units, time 0 = the clip's start.");

  py::module_ p = m.def_submodule("plot", "Figures as `animkit plot` draws them: SVG/PNG files or RGB arrays");
  p.def(
      "interpolants",
      [](const Eigen::VectorXd& times, const Eigen::VectorXd& values, const py::object& tangents_arg,
         const py::object& path, int samples, int scale) {
        if (times.size() != values.size() || times.size() < 2)
          throw InputError("", "times", "needs at least 2 knots, as many values as times");
        const Eigen::VectorXd tangents =
            tangents_arg.is_none() ? Eigen::VectorXd::Zero(times.size()) : tangents_arg.cast<Eigen::VectorXd>();
        if (tangents.size() != times.size()) throw InputError("", "tangents", "one tangent per knot");
        return figure_out(render::interpolant_figure(times, values, tangents, samples), path, scale);
      },
      py::arg("times"), py::arg("values"), py::arg("tangents") = py::none(), py::kw_only(), py::arg("path") = py::none(),
      py::arg("samples") = 400, py::arg("scale") = 2,
      "The knots through every interpolant (linear, natural cubic, Hermite, Catmull-Rom, Bézier): written to path "
      "(.svg/.png) or returned as an (H, W, 3) uint8 image");
  p.def(
      "tracks",
      [](const ScenePtr& s, const std::string& node_name, const py::object& clip_arg, const py::object& path,
         int samples, int scale, const std::string& rotations, const std::string& euler_order,
         std::optional<double> start, std::optional<double> end) {
        const Clip* clip = find_clip(*s, clip_arg);
        if (!clip) throw InputError(s->source, "clip", "the file has no clips");
        int node = -1;
        for (size_t i = 0; i < s->nodes.size(); ++i)
          if (s->nodes[i].name == node_name) node = static_cast<int>(i);
        if (node < 0) throw InputError(s->source, "node", "no node named \"" + node_name + "\"");
        if (rotations != "euler" && rotations != "quaternion")
          throw InputError("", "rotations", "must be \"euler\" or \"quaternion\"");
        render::TrackPlotOptions o;
        o.samples = samples;
        o.euler = rotations == "euler";
        o.euler_order = euler_order;
        o.start = start;
        o.end = end;
        return figure_out(render::track_figure(*s, *clip, node, o), path, scale);
      },
      py::arg("scene"), py::arg("node"), py::arg("clip") = py::none(), py::kw_only(), py::arg("path") = py::none(),
      py::arg("samples") = 400, py::arg("scale") = 2, py::arg("rotations") = "euler", py::arg("euler_order") = "",
      py::arg("start") = py::none(), py::arg("end") = py::none(),
      "Every track of `clip` driving the node, over time (rotations as Euler angles in degrees, or quaternion "
      "components)");
}

}  // namespace animkit::python
