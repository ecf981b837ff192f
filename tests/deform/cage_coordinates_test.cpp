// Mean value and Green coordinates: their defining properties on real meshes (glTF assets from
// ../shared/data) in procedural cages, robustness on and near the cage, bad cages, sparsified
// weights and the weights file.
#include <gtest/gtest.h>

#include <random>

#include "../test_support.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/deform/green_coordinates.h"
#include "animkit/deform/mean_value_coordinates.h"
#include "cage_test_util.h"

namespace animkit {
namespace {

using animkit::box_cage;
using test::affine;
using test::asset_points;
using test::cesium_in_box;
using test::diagonal;
using test::enclosing_box;
using test::Rig;

// A generic affine map with a non-trivial linear part (shear, anisotropic scale, rotation).
void some_affine(Eigen::Matrix3d& A, Eigen::Vector3d& b) {
  A << 1.3, 0.2, -0.4, -0.1, 0.8, 0.3, 0.25, -0.35, 1.6;
  b << 0.5, -2.0, 3.25;
}

double max_row_distance(const CagePoints& a, const CagePoints& b) { return (a - b).rowwise().norm().maxCoeff(); }

Rig fox_in_icosphere() {
  Rig r;
  r.mesh = asset_points("Fox.glb");
  const Eigen::Vector3d lo = r.mesh.colwise().minCoeff().transpose(), hi = r.mesh.colwise().maxCoeff().transpose();
  // An icosphere's inscribed radius at level 1 is ≥ 0.93 R: 0.6 × diagonal clears the mesh.
  test::icosphere((lo + hi) / 2, 0.6 * (hi - lo).norm(), 1, r.cage, r.faces);
  return r;
}

CagePoints deform(const CageWeights& w, const Rig& r, const CagePoints& deformed_cage) {
  CagePoints controls, out;
  cage_controls(w.method, r.cage, deformed_cage, r.faces, controls);
  deform_with_cage(w, controls, out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Mean value coordinates.

TEST(MeanValueCoordinates, PartitionOfUnityAndLinearPrecisionOnCesiumMan) {
  const Rig r = cesium_in_box();
  const CageWeights w = compute_cage_weights(r.cage, r.faces, r.mesh, CageMethod::MeanValue);
  ASSERT_EQ(w.dense.rows(), r.mesh.rows());
  ASSERT_EQ(w.dense.cols(), r.cage.rows());
  EXPECT_LT((w.dense.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-12);
  // Linear precision: Σ w_i v_i = x.
  EXPECT_LT(max_row_distance(w.dense * r.cage, r.mesh), 1e-12 * diagonal(r.mesh));
  // An affine map of the cage moves the mesh by the same map.
  Eigen::Matrix3d A;
  Eigen::Vector3d b;
  some_affine(A, b);
  const CagePoints expected = affine(r.mesh, A, b);
  EXPECT_LT(max_row_distance(deform(w, r, affine(r.cage, A, b)), expected), 1e-9 * diagonal(expected));
  // The identity cage returns the input mesh.
  EXPECT_LT(max_row_distance(deform(w, r, r.cage), r.mesh), 1e-12 * diagonal(r.mesh));
}

TEST(MeanValueCoordinates, LinearPrecisionOnFoxInIcosphere) {
  const Rig r = fox_in_icosphere();
  const CageWeights w = compute_cage_weights(r.cage, r.faces, r.mesh, CageMethod::MeanValue);
  EXPECT_LT((w.dense.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-12);
  Eigen::Matrix3d A;
  Eigen::Vector3d b;
  some_affine(A, b);
  const CagePoints expected = affine(r.mesh, A, b);
  EXPECT_LT(max_row_distance(deform(w, r, affine(r.cage, A, b)), expected), 1e-9 * diagonal(expected));
  // Inside a convex cage the coordinates are non-negative.
  EXPECT_GE(w.dense.minCoeff(), -1e-14);
}

TEST(MeanValueCoordinates, InterpolatesCageVerticesEdgesAndFaces) {
  const Rig r = cesium_in_box(2);
  CageWeightMatrix W;
  mean_value_coordinates(r.cage, r.faces, r.cage, W);
  EXPECT_LT((W - CageWeightMatrix::Identity(r.cage.rows(), r.cage.rows())).cwiseAbs().maxCoeff(), 1e-15);
  // Points on faces and on edges: exactly the face's barycentric coordinates.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  CagePoints P(2 * r.faces.rows(), 3);
  std::vector<Eigen::Vector3d> bary;
  for (Eigen::Index f = 0; f < r.faces.rows(); ++f) {
    double a = u(rng), b = u(rng) * (1 - a);
    const Eigen::Vector3d on_face(a, b, 1 - a - b), on_edge(0.3, 0.7, 0);
    for (const Eigen::Vector3d& c : {on_face, on_edge}) {
      P.row(bary.size()) =
          c[0] * r.cage.row(r.faces(f, 0)) + c[1] * r.cage.row(r.faces(f, 1)) + c[2] * r.cage.row(r.faces(f, 2));
      bary.push_back(c);
    }
  }
  mean_value_coordinates(r.cage, r.faces, P, W);
  ASSERT_TRUE(W.allFinite());
  EXPECT_LT(max_row_distance(W * r.cage, P), 1e-12 * diagonal(r.cage));
  for (Eigen::Index f = 0; f < r.faces.rows(); ++f) {
    const Eigen::Index row = 2 * f;  // on the face's interior: only its three vertices weigh
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(W(row, r.faces(f, k)), bary[row][k], 1e-12);
    EXPECT_NEAR(W.row(row).cwiseAbs().sum(), 1, 1e-12);
  }
}

TEST(MeanValueCoordinates, RobustVeryNearTheCageAndOutsideIt) {
  const Rig r = cesium_in_box(2);
  const double size = diagonal(r.cage);
  // Points at distances 1e-2 … 1e-15 × size inside and outside of a face, an edge and a vertex.
  std::vector<Eigen::RowVector3d> P;
  const Eigen::RowVector3d a = r.cage.row(r.faces(0, 0)), b = r.cage.row(r.faces(0, 1)), c = r.cage.row(r.faces(0, 2));
  const Eigen::RowVector3d n = (b - a).cross(c - a).normalized();
  const Eigen::RowVector3d face_point = 0.2 * a + 0.3 * b + 0.5 * c, edge_point = 0.4 * a + 0.6 * b;
  for (double d = 1e-2; d >= 1e-15; d /= 10)
    for (double s : {-1.0, 1.0})
      for (const Eigen::RowVector3d& base : {face_point, edge_point, a}) P.push_back(base + s * d * size * n);
  // Far outside too.
  P.push_back(Eigen::RowVector3d(3, -2, 5) * size);
  CagePoints X(P.size(), 3);
  for (size_t i = 0; i < P.size(); ++i) X.row(i) = P[i];
  const CageWeights w = compute_cage_weights(r.cage, r.faces, X, CageMethod::MeanValue);
  ASSERT_TRUE(w.dense.allFinite());
  EXPECT_LT((w.dense.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-10);
  Eigen::Matrix3d A;
  Eigen::Vector3d t;
  some_affine(A, t);
  const CagePoints expected = affine(X, A, t);
  const CagePoints got = deform(w, Rig{X, r.cage, r.faces}, affine(r.cage, A, t));
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    EXPECT_LT((got.row(i) - expected.row(i)).norm(), 1e-9 * std::max(size, expected.row(i).norm())) << "point " << i;
}

// ---------------------------------------------------------------------------------------------
// Green coordinates.

TEST(GreenCoordinates, ReproduceIdentityRotationsAndUniformScalings) {
  const Rig r = cesium_in_box(3);
  const CageWeights w = compute_cage_weights(r.cage, r.faces, r.mesh, CageMethod::Green);
  ASSERT_EQ(w.dense.cols(), r.cage.rows() + r.faces.rows());
  EXPECT_LT((w.dense.leftCols(r.cage.rows()).rowwise().sum().array() - 1).abs().maxCoeff(), 1e-9);
  const double size = diagonal(r.mesh);
  EXPECT_LT(max_row_distance(deform(w, r, r.cage), r.mesh), 1e-9 * size);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.7, -1.5, 2);
  for (double s : {1.0, 0.25, 3.0}) {
    const Eigen::Matrix3d A = s * R;
    const CagePoints expected = affine(r.mesh, A, t);
    EXPECT_LT(max_row_distance(deform(w, r, affine(r.cage, A, t)), expected), 1e-9 * diagonal(expected))
        << "scale " << s;
  }
}

TEST(GreenCoordinates, FoxInIcosphereAndShapePreservingStretch) {
  const Rig r = fox_in_icosphere();
  const CageWeights w = compute_cage_weights(r.cage, r.faces, r.mesh, CageMethod::Green);
  EXPECT_LT(max_row_distance(deform(w, r, r.cage), r.mesh), 1e-9 * diagonal(r.mesh));
  // Stretch the cage 2× along x: Green coordinates are quasi-conformal, so the mesh also
  // thickens in y and z (MVC would reproduce the anisotropic map exactly).
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  A(0, 0) = 2;
  const CagePoints got = deform(w, r, affine(r.cage, A, Eigen::Vector3d::Zero()));
  ASSERT_TRUE(got.allFinite());
  const Eigen::RowVector3d ext0 = r.mesh.colwise().maxCoeff() - r.mesh.colwise().minCoeff();
  const Eigen::RowVector3d ext1 = got.colwise().maxCoeff() - got.colwise().minCoeff();
  EXPECT_GT(ext1.x() / ext0.x(), 1.5);
  EXPECT_GT(ext1.y() / ext0.y(), 1.05);
}

TEST(GreenCoordinates, PointsOutsideTheCageAreRejected) {
  Rig r = cesium_in_box(2);
  r.mesh.row(5) = r.cage.colwise().maxCoeff() * 2;
  test::expect_input_error([&] { compute_cage_weights(r.cage, r.faces, r.mesh, CageMethod::Green, 0, "cage.obj"); },
                           {"cage.obj", "mesh vertex 5", "outside the cage"});
}

TEST(GreenCoordinates, ScaledNormalsFollowThePaper) {
  const Rig r = cesium_in_box(1);
  CagePoints out;
  green_scaled_normals(r.cage, r.cage * 3.0, r.faces, out);
  EXPECT_LT((out.rowwise().norm().array() - 3).abs().maxCoeff(), 1e-12);
  green_scaled_normals(r.cage, r.cage, r.faces, out);
  EXPECT_LT((out.rowwise().norm().array() - 1).abs().maxCoeff(), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Bad cages.

TEST(CageValidation, NamesTheProblemAndTheFace) {
  const Rig r = cesium_in_box(1);
  EXPECT_NO_THROW(validate_cage(r.cage, r.faces, "c.obj"));
  {  // open: drop the last face
    const CageFaces F = r.faces.topRows(r.faces.rows() - 1);
    test::expect_input_error([&] { validate_cage(r.cage, F, "c.obj"); }, {"c.obj", "face", "not closed"});
  }
  {  // inconsistent orientation: flip face 3
    CageFaces F = r.faces;
    std::swap(F(3, 1), F(3, 2));
    test::expect_input_error([&] { validate_cage(r.cage, F, "c.obj"); }, {"face 3", "oriented inconsistently"});
  }
  {  // non-manifold: a second copy of a face (its edges are then shared by 3+ faces)
    CageFaces F(r.faces.rows() + 2, 3);
    F.topRows(r.faces.rows()) = r.faces;
    F.row(r.faces.rows()) = r.faces.row(0);
    F.row(r.faces.rows() + 1) = r.faces.row(0).reverse();
    const std::string msg = test::expect_input_error([&] { validate_cage(r.cage, F, "c.obj"); }, {"face"});
    EXPECT_TRUE(test::contains(msg, "non-manifold") || test::contains(msg, "inconsistently")) << msg;
  }
  {  // degenerate: a repeated index, and a zero-area face
    CageFaces F = r.faces;
    F(2, 1) = F(2, 0);
    test::expect_input_error([&] { validate_cage(r.cage, F, "c.obj"); }, {"face 2", "degenerate"});
    CagePoints V = r.cage;
    V.row(r.faces(4, 2)) = 0.5 * (V.row(r.faces(4, 0)) + V.row(r.faces(4, 1)));
    test::expect_input_error([&] { validate_cage(V, r.faces, "c.obj"); }, {"face", "degenerate (zero area)"});
  }
  {  // inward
    CageFaces F = r.faces;
    F.col(1).swap(F.col(2));
    test::expect_input_error([&] { validate_cage(r.cage, F, "c.obj"); }, {"inward"});
  }
  {  // out of range
    CageFaces F = r.faces;
    F(1, 0) = 999;
    test::expect_input_error([&] { validate_cage(r.cage, F, "c.obj"); }, {"face 1", "999"});
  }
  {  // deformed cage with another topology
    CageFaces F = r.faces;
    std::swap(F(6, 0), F(6, 1));
    test::expect_input_error([&] { check_same_cage_topology(r.cage, r.faces, r.cage, F, "d.obj"); },
                             {"d.obj", "face 6", "same topology"});
    const CagePoints fewer = r.cage.topRows(r.cage.rows() - 1);
    test::expect_input_error([&] { check_same_cage_topology(r.cage, r.faces, fewer, {}, "d.obj"); }, {"vertices"});
  }
}

// ---------------------------------------------------------------------------------------------
// Sparse weights and the weights file.

TEST(CageWeights, SparsifiedWithinTheDocumentedBound) {
  const Rig r = cesium_in_box(4);
  for (CageMethod method : {CageMethod::MeanValue, CageMethod::Green}) {
    const CageWeights dense = compute_cage_weights(r.cage, r.faces, r.mesh, method);
    CageWeights sparse = dense;
    const double tau = 1e-3;
    sparsify_cage_weights(sparse, tau);
    ASSERT_TRUE(sparse.is_sparse);
    EXPECT_LT(sparse.stored(), dense.stored()) << to_string(method);
    // A bending deformation of the cage.
    CagePoints bent = r.cage;
    for (Eigen::Index i = 0; i < bent.rows(); ++i) bent(i, 0) += 0.3 * bent(i, 1) * bent(i, 1);
    const CagePoints exact = deform(dense, r, bent), approx = deform(sparse, r, bent);
    CagePoints normals;
    green_scaled_normals(r.cage, bent, r.faces, normals);
    const double s_max = method == CageMethod::Green ? normals.rowwise().norm().maxCoeff() : 0;
    const double bound = tau / (1 - tau) * diagonal(bent) + tau * dense.cage_size * s_max;
    EXPECT_LT(max_row_distance(exact, approx), bound) << to_string(method);
    // Translating the cage translates the sparse result exactly (kept weights are renormalised).
    const CagePoints moved = bent.rowwise() + Eigen::RowVector3d(1, 2, 3);
    const CagePoints expected = approx.rowwise() + Eigen::RowVector3d(1, 2, 3);
    // (To Σ φ's own precision for Green, 1e-9.)
    EXPECT_LT(max_row_distance(deform(sparse, r, moved), expected), 1e-8 * diagonal(r.mesh)) << to_string(method);
  }
}

}  // namespace
}  // namespace animkit
