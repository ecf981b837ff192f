// animkit plot [--knots T:V,...] [--tangents M,...] --out OUT.(svg|png)
// animkit plot FILE [--clip C] --joint NAME --out OUT.(svg|png)
#include <cmath>
#include <cstdio>
#include <sstream>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/load.h"
#include "animkit/render/plot.h"
#include "animkit/core/text.h"
#include "cli_common.h"

namespace animkit::cli {

namespace {

std::vector<double> parse_numbers(const std::string& text, const std::string& where, char separator) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, separator);) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (...) {
      used = 0;
    }
    while (used < item.size() && item[used] == ' ') ++used;
    if (item.empty() || used != item.size() || !std::isfinite(v))
      throw InputError("", where, "\"" + item + "\" is not a finite number");
    out.push_back(v);
  }
  return out;
}

}  // namespace

Runner add_plot(CLI::App& app) {
  struct Opts {
    std::string file, clip, joint, knots = "0:0,1:2,1.5:1.2,3:1.8,4:-0.5,5.5:0.5", tangents = "2.5,0,-1.5,0.5,0,1", out;
    int samples = 400;
    std::string rotations = "euler", euler;
    std::optional<double> start, end;
    LoadOptions load;
  };
  auto o = std::make_shared<Opts>();
  add_load_options(app, &o->load);
  app.add_option("FILE", o->file, "Scene file (.gltf, .glb, .bvh, .asf, .amc): plot a joint's tracks (with --joint)");
  app.add_option("--clip", o->clip, "Clip name or index (default: the first)");
  app.add_option("--joint", o->joint, "Node name whose tracks are plotted");
  auto* knots =
      app.add_option("--knots", o->knots, "Knots TIME:VALUE,... for the interpolant comparison")->capture_default_str();
  auto* tangents = app.add_option("--tangents", o->tangents, "Hermite tangents (value per second), one per knot")
                       ->capture_default_str();
  app.add_option("--samples", o->samples, "Samples per curve")->check(CLI::Range(16, 20000))->capture_default_str();
  app.add_option("--rotations", o->rotations,
                 "Rotation tracks as euler (angles in degrees, continuous; default) or quaternion (components)")
      ->check(CLI::IsMember({"euler", "quaternion"}));
  app.add_option("--euler", o->euler, "Euler order (default: the joint's BVH channel order, else ZXY)");
  app.add_option("--start", o->start, "First time plotted (seconds; default: the clip's start)");
  app.add_option("--end", o->end, "Last time plotted (seconds; default: the clip's end)");
  app.add_option("--out", o->out, "Output .svg or .png")->required();
  return [o, knots, tangents]() {
    const std::string ext = file_extension(o->out);
    if (ext != ".svg" && ext != ".png")
      throw InputError(o->out, "--out", "unknown extension \"" + ext + "\": plots are written as .svg or .png");
    render::Figure figure;
    if (!o->file.empty()) {
      if (o->joint.empty()) throw InputError(o->file, "--joint", "name the node whose tracks to plot (--joint NAME)");
      if (knots->count() || tangents->count())
        throw InputError(o->file, "--knots", "--knots/--tangents plot curves, not a file's tracks");
      const Scene scene = load_scene(o->file, o->load);
      if (scene.clips.empty()) throw InputError(o->file, "--clip", "the file has no clips");
      const Clip& clip = scene.clips[o->clip.empty() ? 0 : scene.find_clip(o->clip)];
      int node = -1;
      for (size_t i = 0; i < scene.nodes.size(); ++i)
        if (scene.nodes[i].name == o->joint) node = static_cast<int>(i);
      if (node < 0) {
        std::vector<std::string> names;
        for (const Node& n : scene.nodes) names.push_back(n.name);
        throw InputError(o->file, "--joint", unknown_name_message("node", o->joint, names));
      }
      render::TrackPlotOptions to;
      to.samples = o->samples;
      to.euler = o->rotations == "euler";
      to.euler_order = o->euler;
      to.start = o->start;
      to.end = o->end;
      figure = render::track_figure(scene, clip, node, to);
    } else {
      if (!o->joint.empty() || !o->clip.empty()) throw InputError("", "--joint", "--joint and --clip need a FILE");
      std::vector<double> t, v;
      std::stringstream ss(o->knots);
      for (std::string item; std::getline(ss, item, ',');) {
        const std::vector<double> tv = parse_numbers(item, "--knots", ':');
        if (tv.size() != 2) throw InputError("", "--knots", "expected TIME:VALUE, got \"" + item + "\"");
        t.push_back(tv[0]);
        v.push_back(tv[1]);
      }
      std::vector<double> m = parse_numbers(o->tangents, "--tangents", ',');
      if (knots->count() && !tangents->count()) m.assign(t.size(), 0.0);  // new knots: flat tangents unless given
      if (m.size() != t.size())
        throw InputError("", "--tangents",
                         std::to_string(m.size()) + " tangents for " + std::to_string(t.size()) + " knots");
      figure = render::interpolant_figure(Eigen::Map<Eigen::VectorXd>(t.data(), t.size()),
                                          Eigen::Map<Eigen::VectorXd>(v.data(), v.size()),
                                          Eigen::Map<Eigen::VectorXd>(m.data(), m.size()), o->samples);
    }
    render::save_figure(figure, o->out);
    std::printf("wrote %s (%zu panels)\n", o->out.c_str(), figure.panels.size());
    return 0;
  };
}

}  // namespace animkit::cli
