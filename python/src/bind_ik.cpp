// animkit.ik: the double-precision IK model (from a scene's skeleton or a chain description),
// forward kinematics and every solver behind one call.
#include "animkit/core/error.h"
#include "animkit/ik/limits.h"
#include "animkit/ik/skeleton_ik.h"
#include "animkit/ik/solve.h"
#include "animkit/io/ik_chains.h"
#include "common.h"

namespace animkit::python {
namespace {

using ModelPtr = std::shared_ptr<ik::Model>;

Eigen::Vector3d vec3(const py::handle& h, const std::string& where) {
  const auto a = py::cast<py::array_t<double, py::array::c_style | py::array::forcecast>>(h);
  if (a.size() != 3) throw InputError("", where, "must have 3 numbers, not " + std::to_string(a.size()));
  Eigen::Vector3d v(a.data()[0], a.data()[1], a.data()[2]);
  if (!v.allFinite()) throw InputError("", where, "must be finite");
  return v;
}

int joint_index(const ik::Model& model, const py::handle& h, const std::string& where) {
  if (py::isinstance<py::int_>(h)) {
    const long j = h.cast<long>();
    if (j < 0 || j >= model.size())
      throw InputError("", where, "no joint " + std::to_string(j) + " (the model has " + std::to_string(model.size()) + ")");
    return static_cast<int>(j);
  }
  const std::string name = h.cast<std::string>();
  const int j = model.find(name);
  if (j < 0) throw InputError("", where, "no joint named \"" + name + "\"");
  return j;
}

// A target: {"joint": name or index, "position": (3,), "rotation": (4,) x y z w, "point": (3,)
// in the joint's frame, "weight", "orientation_weight"}; or a mapping name → position.
std::vector<ik::Effector> effectors(const ik::Model& model, const py::object& targets) {
  std::vector<ik::Effector> out;
  if (py::isinstance<py::dict>(targets) && !targets.cast<py::dict>().contains("joint")) {
    for (auto [k, v] : targets.cast<py::dict>()) {
      ik::Effector e;
      const std::string where = "targets[" + py::str(k).cast<std::string>() + "]";
      e.joint = joint_index(model, k, where);
      e.target_position = vec3(v, where);
      out.push_back(e);
    }
    return out;
  }
  const py::list list = py::isinstance<py::dict>(targets) ? py::list(py::make_tuple(targets)) : py::list(targets);
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = "targets[" + std::to_string(i) + "]";
    const py::dict d = list[i].cast<py::dict>();
    ik::Effector e;
    if (!d.contains("joint")) throw InputError("", where, "needs a \"joint\"");
    e.joint = joint_index(model, d["joint"], where + ".joint");
    e.use_position = d.contains("position");
    if (e.use_position) e.target_position = vec3(d["position"], where + ".position");
    if (d.contains("point")) e.point = vec3(d["point"], where + ".point");
    if (d.contains("rotation")) {
      const auto a = py::cast<py::array_t<double, py::array::c_style | py::array::forcecast>>(d["rotation"]);
      if (a.size() != 4) throw InputError("", where + ".rotation", "must be a quaternion x, y, z, w");
      Eigen::Quaterniond q(a.data()[3], a.data()[0], a.data()[1], a.data()[2]);
      if (!q.coeffs().allFinite() || q.norm() < 1e-12)
        throw InputError("", where + ".rotation", "must be a finite, non-zero quaternion");
      e.use_orientation = true;
      e.target_orientation = q.normalized();
    }
    if (!e.use_position && !e.use_orientation)
      throw InputError("", where, "needs a \"position\", a \"rotation\" or both");
    if (d.contains("weight")) e.position_weight = d["weight"].cast<double>();
    if (d.contains("orientation_weight")) e.orientation_weight = d["orientation_weight"].cast<double>();
    out.push_back(e);
  }
  return out;
}

ModelPtr without_limits(const ik::Model& model) {
  auto m = std::make_shared<ik::Model>();
  for (ik::Joint j : model.joints) {
    j.lower = -std::numeric_limits<double>::infinity();
    j.upper = std::numeric_limits<double>::infinity();
    j.ball = ik::BallLimits{};
    j.translation_lower.setConstant(-std::numeric_limits<double>::infinity());
    j.translation_upper.setConstant(std::numeric_limits<double>::infinity());
    m->add_joint(j);
  }
  m->finalize();
  return m;
}

py::dict solve(const ModelPtr& model_in, const py::object& targets, const py::object& q0, const std::string& solver,
               bool limits, int max_iterations, double position_tolerance, double orientation_tolerance,
               double regularization, const std::vector<py::object>& locked, int max_restarts) {
  const ModelPtr model = limits ? model_in : without_limits(*model_in);
  ik::Problem problem;
  problem.effectors = effectors(*model, targets);
  problem.regularization = regularization;
  for (size_t i = 0; i < locked.size(); ++i)
    problem.locked.push_back(joint_index(*model, locked[i], "locked[" + std::to_string(i) + "]"));
  ik::SolveOptions o;
  if (!ik::parse_solver(solver, o.solver))
    throw InputError("", "solver", "unknown solver \"" + solver + "\" (dls, jt, gd, ccd, fabrik, two-bone)");
  o.max_iterations = max_iterations;
  o.position_tolerance = position_tolerance;
  o.orientation_tolerance = orientation_tolerance;
  o.max_restarts = max_restarts;
  Eigen::VectorXd q = model->neutral;
  if (!q0.is_none()) {
    const auto a = q0.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
    if (a.size() != model->nq)
      throw InputError("", "q0", "has " + std::to_string(a.size()) + " values, the model needs " +
                                     std::to_string(model->nq));
    q = Eigen::Map<const Eigen::VectorXd>(a.data(), model->nq);
  }
  ik::Result r;
  {
    py::gil_scoped_release release;
    ik::Workspace ws;
    ik::solve(*model, problem, o, ws, q, r);
  }
  py::array_t<double> qa(model->nq), errors({static_cast<py::ssize_t>(r.errors.size()), py::ssize_t(2)});
  std::copy(q.data(), q.data() + q.size(), qa.mutable_data());
  for (size_t i = 0; i < r.errors.size(); ++i) {
    errors.mutable_data()[2 * i] = r.errors[i].position;
    errors.mutable_data()[2 * i + 1] = r.errors[i].orientation;
  }
  py::dict d;
  d["q"] = qa;
  d["errors"] = errors;
  d["status"] = ik::to_string(r.status);
  d["iterations"] = r.iterations;
  d["cost"] = r.cost;
  return d;
}

py::array_t<double> fk(const ik::Model& model, const py::array_t<double, py::array::c_style | py::array::forcecast>& q) {
  if (q.size() != model.nq)
    throw InputError("", "q", "has " + std::to_string(q.size()) + " values, the model needs " + std::to_string(model.nq));
  ik::Workspace ws;
  forward_kinematics(model, Eigen::Map<const Eigen::VectorXd>(q.data(), model.nq), ws);
  py::array_t<double> out({static_cast<py::ssize_t>(model.size()), py::ssize_t(4), py::ssize_t(4)});
  double* p = out.mutable_data();
  for (int j = 0; j < model.size(); ++j, p += 16) {
    Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> m(p);
    m.setIdentity();
    m.topLeftCorner<3, 3>() = ws.R[j];
    m.topRightCorner<3, 1>() = ws.p[j];
  }
  return out;
}

}  // namespace

void bind_ik(py::module_& parent) {
  py::module_ m = parent.def_submodule("ik", "Inverse kinematics over a double-precision joint model");
  py::class_<ik::Model, ModelPtr>(m, "Model",
                                  "A joint model (parent before child). q: ball joints as quaternions x, y, z, w, "
                                  "hinges/slides one value, free joints translation then quaternion.")
      .def_static(
          "from_scene",
          [](const ScenePtr& s, bool root_translates) {
            ik::SkeletonModelOptions o;
            o.root_translates = root_translates;
            return ModelPtr(std::make_shared<ik::Model>(ik::model_from_skeleton(s->skeleton, {}, o)));
          },
          py::arg("scene"), py::kw_only(), py::arg("root_translates") = false,
          "Every skeleton joint a ball joint at its rest pose (roots free with root_translates)")
      .def_static(
          "from_chain",
          [](const std::string& path, const std::string& name) {
            const std::vector<ik::ChainDescription> chains = load_ik_chains(path);
            for (const ik::ChainDescription& c : chains)
              if (name.empty() || c.name == name) return ModelPtr(std::make_shared<ik::Model>(ik::model_from_chain(c)));
            throw InputError(path, "chains", "no chain named \"" + name + "\"");
          },
          py::arg("path"), py::arg("name") = "", "A serial chain from a chains.json file (the first, or by name)")
      .def_property_readonly("joints",
                             [](const ik::Model& m) {
                               std::vector<std::string> n;
                               for (const ik::Joint& j : m.joints) n.push_back(j.name);
                               return n;
                             })
      .def_property_readonly("parents",
                             [](const ik::Model& m) {
                               std::vector<int> p;
                               for (const ik::Joint& j : m.joints) p.push_back(j.parent);
                               return p;
                             })
      .def_readonly("nq", &ik::Model::nq)
      .def_readonly("nv", &ik::Model::nv)
      .def_property_readonly("neutral",
                             [](const ik::Model& m) {
                               py::array_t<double> a(m.nq);
                               std::copy(m.neutral.data(), m.neutral.data() + m.nq, a.mutable_data());
                               return a;
                             })
      .def("fk", &fk, py::arg("q"), "World frames (J, 4, 4) float64 of every joint at configuration q")
      .def("within_limits",
           [](const ik::Model& m, const py::array_t<double, py::array::c_style | py::array::forcecast>& q) {
             if (q.size() != m.nq) throw InputError("", "q", "has the wrong size");
             return ik::within_limits(m, Eigen::Map<const Eigen::VectorXd>(q.data(), m.nq), 1e-9);
           })
      .def("solve", &solve, py::arg("targets"), py::kw_only(), py::arg("q0") = py::none(), py::arg("solver") = "dls",
           py::arg("limits") = true, py::arg("max_iterations") = 100, py::arg("position_tolerance") = 1e-5,
           py::arg("orientation_tolerance") = 1e-4, py::arg("regularization") = 0.0,
           py::arg("locked") = std::vector<py::object>{}, py::arg("max_restarts") = 0,
           "Solves for targets (a list of {joint, position, rotation (x, y, z, w), point, weight} or a dict "
           "joint → position) from q0 (default: neutral) with solver dls, jt, gd, ccd, fabrik or two-bone. "
           "Returns {q, errors (K, 2): position and orientation error, status, iterations, cost}.");
}

}  // namespace animkit::python
