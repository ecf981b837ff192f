// Scenes: load/save, the skeleton and meshes as numpy views, clip sampling with FK, posing
// (morph + skin) and skinning on plain arrays.
#include <cstring>
#include <mutex>

#include "animkit/core/error.h"
#include "animkit/deform/dual_quaternion_skinning.h"
#include "animkit/io/load.h"
#include "animkit/scene/pose.h"
#include "animkit/skeleton/skeleton.h"
#include "common.h"

namespace animkit::python {
namespace {

constexpr py::ssize_t kF = sizeof(float);

py::array_t<float> points_view(const Points& p, py::handle owner) {
  return view<float>(p.data(), {p.rows(), 3}, {3 * kF, kF}, owner);
}

py::dict primitive_dict(const Primitive& p, py::handle owner) {
  py::dict d;
  d["positions"] = points_view(p.positions, owner);
  d["normals"] = p.normals.rows() ? py::object(points_view(p.normals, owner)) : py::object(py::none());
  d["indices"] = view<uint32_t>(p.indices.data(), {static_cast<py::ssize_t>(p.indices.size() / 3), 3},
                                {3 * py::ssize_t(sizeof(uint32_t)), py::ssize_t(sizeof(uint32_t))}, owner);
  const py::ssize_t k = p.influences.per_vertex, n = static_cast<py::ssize_t>(p.influences.vertex_count());
  if (k) {
    d["joints"] = view<uint16_t>(p.influences.joints.data(), {n, k}, {k * 2, 2}, owner);
    d["weights"] = view<float>(p.influences.weights.data(), {n, k}, {k * kF, kF}, owner);
  } else {
    d["joints"] = py::none();
    d["weights"] = py::none();
  }
  py::list targets;
  for (const MorphTarget& t : p.targets) {
    py::dict td;
    td["name"] = t.name;
    td["indices"] = view<uint32_t>(t.indices.data(), {static_cast<py::ssize_t>(t.indices.size())}, {4}, owner);
    td["position_deltas"] = points_view(t.position_deltas, owner);
    td["normal_deltas"] = t.normal_deltas.rows() ? py::object(points_view(t.normal_deltas, owner)) : py::none();
    targets.append(td);
  }
  d["targets"] = targets;
  return d;
}

// Preparing a cursor (the SoA copy of a clip's keys, sorted by when playback needs them) costs
// far more than sampling a frame (~20 ms for CMU 01_01's 2752 frames × 96 channels): it is done
// once per clip of a scene object and kept with it; each call starts from a copy (Scenes are
// immutable from Python, so the clips' addresses stay valid).
struct CursorCache {
  std::mutex mutex;
  std::vector<std::unique_ptr<SamplingCursor>> by_clip;
};

SamplingCursor prepared_cursor(const ScenePtr& s, const Clip* clip) {
  py::object self = py::cast(s);
  if (!py::hasattr(self, "_cursor_cache"))
    self.attr("_cursor_cache") =
        py::capsule(new CursorCache, [](void* p) { delete static_cast<CursorCache*>(p); });
  auto* cache = static_cast<CursorCache*>(self.attr("_cursor_cache").cast<py::capsule>().get_pointer());
  const size_t i = static_cast<size_t>(clip - s->clips.data());
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(cache->mutex);
  if (cache->by_clip.size() < s->clips.size()) cache->by_clip.resize(s->clips.size());
  if (!cache->by_clip[i]) {
    cache->by_clip[i] = std::make_unique<SamplingCursor>();
    cache->by_clip[i]->reset(*clip);
  }
  return *cache->by_clip[i];
}

void warm_workspace(const ScenePtr& s, const Clip* clip, PoseWorkspace& ws) {
  if (!clip) return;
  ws.cursor = prepared_cursor(s, clip);
  ws.cursor_clip = clip;
}

std::vector<float> times_vector(const py::array_t<double, py::array::forcecast>& times) {
  std::vector<float> t(static_cast<size_t>(times.size()));
  const double* p = times.data();
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(p[i]) || std::abs(p[i]) > 3.4028234663852886e38)
      throw InputError("", "times[" + std::to_string(i) + "]", "must be a finite number of seconds");
    t[i] = static_cast<float>(p[i]);
  }
  return t;
}

// The CLI's time arithmetic: times are seconds in double, sampled in float.
py::object sample(const ScenePtr& s, const py::object& clip_arg, const py::array_t<double, py::array::forcecast>& times,
                  bool local, bool loop) {
  const Clip* clip = find_clip(*s, clip_arg);
  const std::vector<float> t = times_vector(times);
  const py::ssize_t nt = static_cast<py::ssize_t>(t.size()), nj = s->skeleton.size();
  py::array_t<float> world({nt, nj, py::ssize_t(4), py::ssize_t(4)});
  // The local TRS arrays only when asked for (they are 60 % of the world's size).
  const py::ssize_t nl = local ? nt : 0;
  py::array_t<float> tr({nl, nj, py::ssize_t(3)}), rot({nl, nj, py::ssize_t(4)}), sc({nl, nj, py::ssize_t(3)});
  float *pw = world.mutable_data(), *pt = tr.mutable_data(), *pr = rot.mutable_data(), *ps = sc.mutable_data();
  PoseWorkspace ws;
  warm_workspace(s, clip, ws);
  {
    py::gil_scoped_release release;
    PoseOptions opt;
    opt.meshes = false;
    opt.extrapolation = loop ? Extrapolation::Loop : Extrapolation::Clamp;
    PosedScene posed;
    for (py::ssize_t i = 0; i < nt; ++i) {
      pose_scene(*s, clip, t[i], opt, ws, posed);
      for (py::ssize_t j = 0; j < nj; ++j, pw += 16)
        store_row_major(pw, ws.joint_world[j]);
      if (local)
        for (py::ssize_t j = 0; j < nj; ++j, pt += 3, pr += 4, ps += 3) {
          const Transform& x = ws.locals[j];
          std::memcpy(pt, x.translation.data(), 3 * sizeof(float));
          std::memcpy(pr, x.rotation.coeffs().data(), 4 * sizeof(float));  // x, y, z, w
          std::memcpy(ps, x.scale.data(), 3 * sizeof(float));
        }
    }
  }
  flush_warnings();
  if (!local) return world;
  py::dict d;
  d["world"] = world;
  d["translation"] = tr;
  d["rotation"] = rot;
  d["scale"] = sc;
  return d;
}

py::dict pose(const ScenePtr& s, const py::object& clip_arg, double time, const std::string& skinning, bool loop,
              bool rest) {
  if (!std::isfinite(time) || std::abs(time) > 3.4028234663852886e38)
    throw InputError("", "time", "must be a finite number of seconds within single precision");
  const Clip* clip = rest ? nullptr : find_clip(*s, clip_arg);
  PoseOptions opt;
  opt.extrapolation = loop ? Extrapolation::Loop : Extrapolation::Clamp;
  opt.skinning = parse_skinning(skinning);
  auto posed = std::make_shared<PosedScene>();
  PoseWorkspace ws;
  warm_workspace(s, clip, ws);
  {
    py::gil_scoped_release release;
    pose_scene(*s, clip, static_cast<float>(time), opt, ws, *posed);
    require_finite_pose(*s, *posed, static_cast<float>(time));
  }
  flush_warnings();
  py::dict d;
  d["clip"] = clip ? py::object(py::str(clip->name)) : py::object(py::none());
  d["time"] = time;
  d["node_world"] = matrices_array(posed->node_world.data(), posed->node_world.size());
  // The posed vertices are viewed, not copied: the capsule keeps the posed scene alive.
  py::capsule owner(new std::shared_ptr<PosedScene>(posed),
                    [](void* p) { delete static_cast<std::shared_ptr<PosedScene>*>(p); });
  py::list meshes;
  for (const PosedMesh& pm : posed->meshes) {
    py::list prims;
    for (const PosedPrimitive& pp : pm.primitives) {
      py::dict pd;
      pd["positions"] = points_view(pp.positions, owner);
      pd["normals"] = pp.normals.rows() ? py::object(points_view(pp.normals, owner)) : py::object(py::none());
      prims.append(pd);
    }
    py::dict md;
    md["node"] = pm.node;
    md["mesh"] = pm.mesh;
    md["primitives"] = prims;
    meshes.append(md);
  }
  d["meshes"] = meshes;
  return d;
}

template <class T>
const T* checked(const py::array_t<T, py::array::c_style | py::array::forcecast>& a, int ndim, py::ssize_t rows,
                 py::ssize_t cols, const char* name) {
  if (a.ndim() != ndim || (rows >= 0 && a.shape(0) != rows) || (ndim > 1 && cols >= 0 && a.shape(1) != cols))
    throw InputError("", name,
                     "has shape (" + std::to_string(a.ndim() ? a.shape(0) : 0) + (a.ndim() > 1 ? ", " + std::to_string(a.shape(1)) : "") +
                         ", ...), expected " + std::to_string(ndim) + " dimensions" +
                         (rows >= 0 ? " with " + std::to_string(rows) + " rows" : "") +
                         (cols >= 0 ? " and " + std::to_string(cols) + " columns" : ""));
  return a.data();
}

py::tuple skin(const py::array_t<float, py::array::c_style | py::array::forcecast>& positions,
               const py::object& normals_arg,
               const py::array_t<uint16_t, py::array::c_style | py::array::forcecast>& joints,
               const py::array_t<float, py::array::c_style | py::array::forcecast>& weights,
               const py::array_t<float, py::array::c_style | py::array::forcecast>& palette, const std::string& method,
               int threads) {
  const float* p = checked(positions, 2, -1, 3, "positions");
  const py::ssize_t n = positions.shape(0);
  const uint16_t* jp = checked(joints, 2, n, -1, "joints");
  const py::ssize_t k = joints.shape(1);
  const float* wp = checked(weights, 2, n, k, "weights");
  if (palette.ndim() != 3 || palette.shape(1) != 4 || palette.shape(2) != 4)
    throw InputError("", "palette", "must be (P, 4, 4) skinning matrices (world · inverse bind)");
  py::array_t<float, py::array::c_style | py::array::forcecast> normals;
  const bool has_normals = !normals_arg.is_none();
  if (has_normals) {
    normals = normals_arg.cast<py::array_t<float, py::array::c_style | py::array::forcecast>>();
    checked(normals, 2, n, 3, "normals");
  }
  const size_t np = static_cast<size_t>(palette.shape(0));
  std::vector<SkinMatrix> pal(np);
  for (size_t i = 0; i < np; ++i)
    pal[i] = SkinMatrix::from(Eigen::Map<const Eigen::Matrix<float, 4, 4, Eigen::RowMajor>>(palette.data() + 16 * i));
  for (py::ssize_t i = 0; i < n * k; ++i)
    if (jp[i] >= np)
      throw InputError("", "joints[" + std::to_string(i / k) + "][" + std::to_string(i % k) + "]",
                       "joint " + std::to_string(jp[i]) + " is outside the palette of " + std::to_string(np));
  py::array_t<float> out_p({n, py::ssize_t(3)});
  py::array_t<float> out_n(has_normals ? std::vector<py::ssize_t>{n, 3} : std::vector<py::ssize_t>{0, 3});
  const size_t count = static_cast<size_t>(n * 3);
  std::span<const float> in_n = has_normals ? std::span<const float>(normals.data(), count) : std::span<const float>();
  std::span<float> o_n = has_normals ? std::span<float>(out_n.mutable_data(), count) : std::span<float>();
  const SkinningMethod sm = parse_skinning(method);
  std::string why;
  std::vector<DualQuat> dq;
  std::vector<StretchMatrix> stretch;
  bool non_rigid = false;
  if (sm == SkinningMethod::DualQuaternion) {
    dq.resize(np);
    stretch.resize(np);
    if (!dual_quaternion_palette(pal, dq, stretch, &non_rigid, &why)) throw InputError("", "palette", why);
  }
  // The spans both jobs take; then validate (joint indices were checked above) and run.
  const auto run = [&](auto& job) {
    job.influences = static_cast<int>(k);
    job.joints = {jp, static_cast<size_t>(n * k)};
    job.weights = {wp, static_cast<size_t>(n * k)};
    job.in_positions = {p, count};
    job.in_normals = in_n;
    job.out_positions = {out_p.mutable_data(), count};
    job.out_normals = o_n;
    py::gil_scoped_release release;
    return job.validate(&why, false) && run_parallel(job, threads);
  };
  bool ok = false;
  if (sm == SkinningMethod::DualQuaternion) {
    DualQuatSkinningJob job;
    job.palette = dq;
    if (non_rigid) job.stretch = stretch;
    ok = run(job);
  } else {
    SkinningJob job;
    job.method = sm;
    job.palette = pal;
    ok = run(job);
  }
  if (!ok) throw InputError("", "skin", why.empty() ? "the arrays do not agree" : why);
  return py::make_tuple(out_p, has_normals ? py::object(out_n) : py::object(py::none()));
}

// A clip's tracks: joint (an index into the skeleton, or its name when `names` is given), path,
// interpolation and key count.
py::list channel_list(const Clip& c, const std::vector<std::string>* names) {
  py::list l;
  for (const Track& t : c.tracks) {
    py::dict d;
    d["joint"] = names ? py::object(py::str((*names)[t.target])) : py::object(py::int_(t.target));
    d["path"] = to_string(t.path);
    d["interpolation"] = to_string(t.interpolation);
    d["keys"] = t.key_count();
    l.append(d);
  }
  return l;
}

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<Clip>(m, "Clip", "A clip of a scene: keyframed tracks (read-only here)")
      .def_readonly("name", &Clip::name)
      .def_property_readonly("start", &Clip::start_time)
      .def_property_readonly("end", &Clip::end_time)
      .def_property_readonly("duration", &Clip::duration)
      .def_property_readonly(
          "channels",
          [](const Clip& c) { return channel_list(c, nullptr); },
          "per track: joint (index into Scene.joints), path, interpolation, key count")
      .def_readonly("sample_period", &Clip::sample_period, "seconds per frame of a frame-based source (BVH), else 0")
      .def("__repr__", [](const Clip& c) {
        return "<animkit.Clip \"" + c.name + "\" " + std::to_string(c.tracks.size()) + " channels, " +
               std::to_string(c.duration()) + " s>";
      });

  py::class_<Scene, ScenePtr>(m, "Scene", py::dynamic_attr(),
                              "A loaded scene: node hierarchy (its skeleton), meshes, skins, clips. Arrays are "
                              "read-only views into the scene (they keep it alive).")
      .def_readonly("source", &Scene::source)
      .def_readonly("format", &Scene::format)
      .def_property_readonly("joints", [](const Scene& s) { return s.skeleton.names; },
                             "joint names, parent before child (the order of every J axis)")
      .def_property_readonly(
          "parents",
          [](const ScenePtr& s) {
            return view<int>(s->skeleton.parents.data(), {s->skeleton.size()}, {sizeof(int)}, py::cast(s));
          },
          "(J,) int32: each joint's parent, -1 for a root")
      .def_property_readonly(
          "rest",
          [](const Scene& s) {
            std::vector<Mat4> m(s.skeleton.rest.size());
            for (size_t j = 0; j < m.size(); ++j) {
              const Node& n = s.nodes[s.node_of_joint[j]];
              m[j] = n.matrix ? *n.matrix : s.skeleton.rest[j].matrix();
            }
            return matrices_array(m.data(), m.size());
          },
          "(J, 4, 4) float32: each joint's rest transform in its parent's frame")
      .def_property_readonly(
          "rest_world",
          [](const ScenePtr& s) {
            PoseWorkspace ws;
            PosedScene posed;
            PoseOptions opt;
            opt.meshes = false;
            pose_scene(*s, nullptr, 0, opt, ws, posed);
            return matrices_array(ws.joint_world.data(), ws.joint_world.size());
          },
          "(J, 4, 4) float32: each joint's rest transform in the world")
      .def_property_readonly("nodes", [](const Scene& s) {
        std::vector<std::string> n;
        for (const Node& x : s.nodes) n.push_back(x.name);
        return n;
      }, "node names in the file's order")
      .def_property_readonly("node_of_joint", [](const Scene& s) { return s.node_of_joint; })
      .def_property_readonly("joint_of_node", [](const Scene& s) { return s.joint_of_node; })
      .def_property_readonly(
          "clips", [](const ScenePtr& s) {
            py::list l;
            for (const Clip& c : s->clips) l.append(py::cast(&c, py::return_value_policy::reference_internal, py::cast(s)));
            return l;
          })
      .def_property_readonly(
          "meshes",
          [](const ScenePtr& s) {
            const py::handle owner = py::cast(s);
            py::list l;
            for (const Mesh& mesh : s->meshes) {
              py::dict d;
              d["name"] = mesh.name;
              py::list prims;
              for (const Primitive& p : mesh.primitives) prims.append(primitive_dict(p, owner));
              d["primitives"] = prims;
              d["weights"] = mesh.default_weights;
              l.append(d);
            }
            return l;
          },
          "per mesh: name, default morph weights and primitives (positions (N, 3) float32, normals, indices (T, 3) "
          "uint32, joints (N, K) uint16, weights (N, K) float32, morph targets)")
      .def_property_readonly(
          "skins",
          [](const Scene& s) {
            py::list l;
            for (const Skin& k : s.skins) {
              py::dict d;
              d["name"] = k.name;
              d["joints"] = k.joints;
              d["inverse_bind"] = matrices_array(k.inverse_bind.data(), k.inverse_bind.size());
              l.append(d);
            }
            return l;
          },
          "per skin: name, joints (node indices) and inverse_bind (K, 4, 4) float32")
      .def("channels", [](const Scene& s, const py::object& clip_arg) {
        const Clip* c = find_clip(s, clip_arg);
        return c ? channel_list(*c, &s.skeleton.names) : py::list();
      }, py::arg("clip") = py::none(), "the clip's tracks: joint, path, interpolation, key count")
      .def("sample", &sample, py::arg("clip"), py::arg("times"), py::kw_only(), py::arg("local") = false,
           py::arg("loop") = false,
           "World matrices (T, J, 4, 4) float32 of every joint at each time (seconds) of `clip` (name, index or None "
           "for the first). With local=True a dict: world, and the local translation (T, J, 3), rotation (T, J, 4; "
           "x, y, z, w) and scale (T, J, 3).")
      .def("pose", &pose, py::arg("clip") = py::none(), py::arg("time") = 0.0, py::kw_only(),
           py::arg("skinning") = "lbs", py::arg("loop") = false, py::arg("rest") = false,
           "The scene at `time` of `clip`: node_world (N, 4, 4) float32 per node (file order) and per mesh "
           "instance the posed (morphed, skinned) positions and normals of each primitive, as `animkit pose`.")
      .def("save", [](const Scene& s, const std::string& path, const py::object& clip_arg, const std::string& euler,
                      double fps) {
        const Clip* c = find_clip(s, clip_arg);
        {
          py::gil_scoped_release release;
          save_scene(s, c, path, euler, fps);
        }
        flush_warnings();
      }, py::arg("path"), py::kw_only(), py::arg("clip") = py::none(), py::arg("euler_order") = "",
           py::arg("fps") = 0.0,
           "Writes by extension: .glb/.gltf (every clip) or .bvh (`clip` sampled at `fps`, 0: its own rate)")
      .def("__repr__", [](const Scene& s) {
        return "<animkit.Scene \"" + s.source + "\": " + std::to_string(s.skeleton.size()) + " joints, " +
               std::to_string(s.meshes.size()) + " meshes, " + std::to_string(s.clips.size()) + " clips>";
      });

  m.def("load", [](const std::string& path, bool bind_cages, bool allow_external_uris, const std::string& asf,
                   double amc_fps) {
    LoadOptions o;
    o.bind_cages = bind_cages;
    o.gltf.allow_external_uris = allow_external_uris;
    o.asf = asf;
    o.amc_fps = amc_fps;
    ScenePtr s;
    {
      py::gil_scoped_release release;
      s = std::make_shared<Scene>(load_scene(path, o));
    }
    flush_warnings();
    return s;
  }, py::arg("path"), py::kw_only(), py::arg("bind_cages") = true, py::arg("allow_external_uris") = false,
        py::arg("asf") = "", py::arg("amc_fps") = 120.0,
        "Loads a scene by extension: .glb/.gltf (glTF 2.0), .bvh, .osim (OpenSim 4 model), .asf/.amc (Acclaim; an "
        ".amc's skeleton is `asf`, else beside it by CMU's naming, its rate `amc_fps`)");

  m.def("skin", &skin, py::arg("positions"), py::arg("normals"), py::arg("joints"), py::arg("weights"),
        py::arg("palette"), py::kw_only(), py::arg("method") = "lbs", py::arg("threads") = 1,
        "Skins (N, 3) float32 positions (and normals, or None) by (N, K) uint16 joints and float32 weights with "
        "(P, 4, 4) skinning matrices; method \"lbs\", \"dqs\" or \"rigid\". Returns (positions, normals).");
}

}  // namespace animkit::python
