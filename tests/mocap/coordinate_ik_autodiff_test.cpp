// The coordinate IK's analytic Jacobian against automatic differentiation: the model's forward
// kinematics written again here over Ceres' dual numbers (ceres::Jet), from the same stored
// function coefficients, and differentiated exactly, one free coordinate at a time. Lives with
// the mocap tests because it needs Ceres' headers.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "../test_support.h"
#include "animkit/ik/coordinate_ik.h"
#include "animkit/io/osim.h"

using namespace animkit;

namespace {

using J1 = ceres::Jet<double, 1>;

// f(q) for a dual q: the stored form (linear, per-knot cubic with linear ends, polynomial).
J1 value(const CoordinateFunction& f, const J1& q) {
  J1 v(0.0);
  switch (f.kind) {
    case CoordinateFunction::Kind::Linear: v = f.slope * q + f.intercept; break;
    case CoordinateFunction::Kind::Polynomial:
      for (double c : f.coefficients) v = v * q + c;
      break;
    case CoordinateFunction::Kind::Cubic: {
      const double x = q.a;
      if (x < f.x.front()) {
        v = f.a.front() + (q - f.x.front()) * f.b.front();
      } else if (x > f.x.back()) {
        v = f.a.back() + (q - f.x.back()) * f.b.back();
      } else {
        size_t k = static_cast<size_t>(std::upper_bound(f.x.begin(), f.x.end(), x) - f.x.begin());
        k = std::min(k == 0 ? 0 : k - 1, f.x.size() - 2);
        const J1 h = q - f.x[k];
        v = f.a[k] + h * (f.b[k] + h * (f.c[k] + h * f.d[k]));
      }
      break;
    }
  }
  return f.scale * v;
}

using JMat3 = Eigen::Matrix<J1, 3, 3>;
using JVec3 = Eigen::Matrix<J1, 3, 1>;

JMat3 rotation(const Eigen::Vector3d& axis, const J1& angle) {  // Rodrigues
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0)
                                .finished();
  return JMat3::Identity() + sin(angle) * K.cast<J1>() + (J1(1.0) - cos(angle)) * (K * K).cast<J1>();
}

// Marker positions (3 × markers, column-major) with every coordinate's value a dual number.
std::vector<JVec3> markers_at(const Skeleton& sk, const CoordinateModel& cm, const std::vector<ik::CoordinateMarker>& ms,
                             std::vector<J1> q) {
  for (size_t c = 0; c < cm.coordinates.size(); ++c)
    if (cm.coordinates[c].locked) q[c] = J1(cm.coordinates[c].default_value);
  for (int d : cm.coupling_order) q[d] = value(cm.coordinates[d].coupling, q[cm.coordinates[d].independent]);
  std::vector<JMat3> R(sk.size());
  std::vector<JVec3> t(sk.size());
  for (int j = 0; j < sk.size(); ++j) {
    const CoordinateJoint& cj = cm.joints[j];
    JMat3 r = JMat3::Identity();
    JVec3 p = JVec3::Zero();
    for (const CoordinateAxis& a : cj.axes) {
      const J1 v = value(a.function, a.coordinate >= 0 ? q[a.coordinate] : J1(0.0));
      if (a.rotation)
        r = r * rotation(a.axis, v);
      else
        p += a.axis.cast<J1>() * v;
    }
    // local = before · [r | p] · after
    const JMat3 lr = cj.before.linear().cast<J1>() * r * cj.after.linear().cast<J1>();
    const JVec3 lt = cj.before.linear().cast<J1>() * (r * cj.after.translation().cast<J1>() + p) +
                    cj.before.translation().cast<J1>();
    const int parent = sk.parents[j];
    R[j] = parent < 0 ? lr : JMat3(R[parent] * lr);
    t[j] = parent < 0 ? lt : JVec3(R[parent] * lt + t[parent]);
  }
  std::vector<JVec3> out;
  for (const ik::CoordinateMarker& m : ms) out.push_back(R[m.joint] * m.offset.cast<J1>() + t[m.joint]);
  return out;
}

}  // namespace

TEST(CoordinateIk, JacobianMatchesAutomaticDifferentiation) {
  for (const char* model : {"hamner_running/subject02_registered.osim", "gait2354_walk/subject01_simbody.osim",
                            "arm26/arm26.osim"}) {
    const std::string path = test::shared_path(std::string("data/markers/opensim/") + model);
    const OsimModel m = load_osim(path);
    const Scene s = osim_to_scene(m, path);
    const CoordinateModel cm = osim_coordinate_model(m, s.skeleton, path);
    std::vector<ik::CoordinateMarker> markers;
    for (const OsimMarkerPlacement& p : osim_marker_placements(m, s.skeleton, path)) markers.push_back({p.joint, p.offset, -1, 1});
    ik::CoordinateIk solver(s.skeleton, cm, markers);
    Eigen::VectorXd q = cm.defaults();
    for (int k = 0; k < q.size(); ++k) q[k] += 0.4 * std::cos(2.3 * k + 0.1);  // inside the knee's splines' knots
    cm.complete(q);
    const Eigen::MatrixXd J = solver.marker_jacobian(q);
    const Eigen::Matrix3Xd x = solver.marker_positions(q);
    double worst = 0;
    for (size_t f = 0; f < solver.free().size(); ++f) {
      std::vector<J1> qj(q.size());
      for (int k = 0; k < q.size(); ++k) qj[k] = J1(q[k]);
      qj[solver.free()[f]].v[0] = 1;
      const std::vector<JVec3> at = markers_at(s.skeleton, cm, markers, qj);
      for (size_t k = 0; k < markers.size(); ++k)
        for (int c = 0; c < 3; ++c) {
          ASSERT_NEAR(at[k][c].a, x(c, static_cast<Eigen::Index>(k)), 1e-12) << model;  // the same positions
          worst = std::max(worst, std::abs(at[k][c].v[0] - J(static_cast<Eigen::Index>(3 * k + c), static_cast<Eigen::Index>(f))));
        }
    }
    EXPECT_LT(worst, 1e-12) << model;
  }
}
