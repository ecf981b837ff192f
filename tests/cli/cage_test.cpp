// `animkit cage` end to end on OBJ files: a real mesh (CesiumMan's geometry) in a box cage,
// affine and bending cage moves, the weights file, and bad cages reported by line.
#include <gtest/gtest.h>

#include "../test_support.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/io/cage_weights.h"
#include "animkit/io/gltf.h"
#include "animkit/io/obj.h"

namespace animkit {
namespace {

struct Files {
  test::TempDir dir;
  ObjMesh mesh, cage;
  Files() {
    const Scene s = load_gltf(test::gltf_asset("CesiumMan.glb"));
    const Primitive& p = s.meshes[0].primitives[0];
    mesh.positions = p.positions.cast<double>();
    mesh.triangles = p.indices;
    Eigen::Vector3d lo = mesh.positions.colwise().minCoeff().transpose(),
                    hi = mesh.positions.colwise().maxCoeff().transpose();
    const double margin = 0.05 * (hi - lo).norm();
    lo.array() -= margin;
    hi.array() += margin;
    CagePoints V;
    CageFaces F;
    box_cage(lo, hi, 3, V, F);
    cage.positions = V;
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k) cage.triangles.push_back(static_cast<uint32_t>(F(f, k)));
    save_obj(mesh, path("mesh.obj"));
    save_obj(cage, path("cage.obj"));
  }
  std::string path(const std::string& n) const { return dir.file(n); }
  std::string q(const std::string& n) const { return test::shell_quote(path(n)); }
  ObjMesh moved_cage(const Eigen::Matrix3d& A, const Eigen::Vector3d& b) const {
    ObjMesh c = cage;
    c.positions = (cage.positions * A.transpose()).rowwise() + b.transpose();
    return c;
  }
};

TEST(CageCli, AffineCageMoveMovesTheMeshByTheSameMap) {
  Files f;
  Eigen::Matrix3d A;
  A << 1.2, 0.1, 0, -0.2, 0.9, 0.3, 0, 0.1, 1.4;
  const Eigen::Vector3d b(0.5, 1, -2);
  save_obj(f.moved_cage(A, b), f.path("moved.obj"));
  const auto r =
      test::run_cli("cage " + f.q("mesh.obj") + " --cage " + f.q("cage.obj") + " --deformed-cage " + f.q("moved.obj") +
                    " --out " + f.q("out.obj") + " --weights-out " + f.q("w.bin") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "mvc");
  EXPECT_EQ(j["vertices"], f.mesh.positions.rows());
  const ObjMesh out = load_obj(f.path("out.obj"));
  EXPECT_EQ(out.triangles, f.mesh.triangles);
  const CagePoints expected = (f.mesh.positions * A.transpose()).rowwise() + b.transpose();
  const double diag = (expected.colwise().maxCoeff() - expected.colwise().minCoeff()).norm();
  EXPECT_LT((out.positions - expected).rowwise().norm().maxCoeff(), 1e-9 * diag);
  const CageWeights w = load_cage_weights(f.path("w.bin"));
  EXPECT_EQ(w.points(), f.mesh.positions.rows());
  EXPECT_EQ(w.cage_vertices, f.cage.positions.rows());
}

TEST(CageCli, GreenRotationAndSparsifiedMvc) {
  Files f;
  const Eigen::Matrix3d R = 1.5 * Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  save_obj(f.moved_cage(R, Eigen::Vector3d(0, 2, 0)), f.path("moved.obj"));
  const std::string args =
      "cage " + f.q("mesh.obj") + " --cage " + f.q("cage.obj") + " --deformed-cage " + f.q("moved.obj");
  auto r = test::run_cli(args + " --method green --out " + f.q("green.obj"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CagePoints expected = (f.mesh.positions * R.transpose()).rowwise() + Eigen::RowVector3d(0, 2, 0);
  const double diag = (expected.colwise().maxCoeff() - expected.colwise().minCoeff()).norm();
  EXPECT_LT((load_obj(f.path("green.obj")).positions - expected).rowwise().norm().maxCoeff(), 1e-9 * diag);
  r = test::run_cli(args + " --sparsify 1e-3 --out " + f.q("sparse.obj"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT((load_obj(f.path("sparse.obj")).positions - expected).rowwise().norm().maxCoeff(), 3e-3 * diag);
}

TEST(CageCli, BadCagesAreErrorsNamingTheLineAndWriteNothing) {
  Files f;
  // Open: drop the last face (the last line of the file).
  ObjMesh open = f.cage;
  open.triangles.resize(open.triangles.size() - 3);
  save_obj(open, f.path("open.obj"));
  auto r = test::run_cli("cage " + f.q("mesh.obj") + " --cage " + f.q("open.obj") + " --deformed-cage " +
                         f.q("open.obj") + " --out " + f.q("out.obj"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(test::contains(r.err, "open.obj: line ")) << r.err;
  EXPECT_TRUE(test::contains(r.err, "not closed")) << r.err;
  // Flipped face: inconsistent orientation, with the line of that face (2 header lines + vertices).
  ObjMesh flipped = f.cage;
  std::swap(flipped.triangles[3 * 5 + 1], flipped.triangles[3 * 5 + 2]);
  save_obj(flipped, f.path("flipped.obj"));
  r = test::run_cli("cage " + f.q("mesh.obj") + " --cage " + f.q("flipped.obj") + " --deformed-cage " +
                    f.q("flipped.obj") + " --out " + f.q("out.obj"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(test::contains(r.err, "oriented inconsistently")) << r.err;
  // A deformed cage with another topology.
  ObjMesh other = f.cage;
  std::swap(other.triangles[0], other.triangles[1]);
  save_obj(other, f.path("other.obj"));
  r = test::run_cli("cage " + f.q("mesh.obj") + " --cage " + f.q("cage.obj") + " --deformed-cage " + f.q("other.obj") +
                    " --out " + f.q("out.obj"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(test::contains(r.err, "other.obj: line " + std::to_string(2 + f.cage.positions.rows() + 1) + " (face 0)"))
      << r.err;
  EXPECT_TRUE(test::contains(r.err, "same topology")) << r.err;
  // Green coordinates with a mesh vertex outside the cage.
  ObjMesh small = f.moved_cage(0.5 * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  save_obj(small, f.path("small.obj"));
  r = test::run_cli("cage " + f.q("mesh.obj") + " --cage " + f.q("small.obj") + " --deformed-cage " + f.q("small.obj") +
                    " --method green --out " + f.q("out.obj"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(test::contains(r.err, "outside the cage")) << r.err;
  EXPECT_FALSE(test::fs::exists(f.path("out.obj")));
  // Usage errors.
  EXPECT_EQ(test::run_cli("cage " + f.q("mesh.obj") + " --cage " + f.q("cage.obj") + " --deformed-cage " +
                          f.q("cage.obj") + " --method harmonic --out " + f.q("out.obj"))
                .exit_code,
            2);
}

// `cage --key T=CAGE.obj --out RIG.glb`: a cage rig that `info`, `pose` and glTF consumers read.
TEST(CageCli, KeyedCagesMakeARigThatPosesAnywhere) {
  Files f;
  Eigen::Matrix3d A;
  A << 1.1, 0.2, 0, -0.1, 0.8, 0.2, 0.1, 0, 1.3;
  const Eigen::Vector3d b(0.2, 0.5, -0.3);
  save_obj(f.moved_cage(A, b), f.path("moved.obj"));
  auto r = test::run_cli("cage " + f.q("mesh.obj") + " --cage " + f.q("cage.obj") + " --key 0=" + f.q("cage.obj") +
                         " --key 2=" + f.q("moved.obj") + " --out " + f.q("rig.glb") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["keys"], 2);
  EXPECT_EQ(j["clip"], "cage");
  EXPECT_FLOAT_EQ(j["duration"].get<float>(), 2.0f);

  r = test::run_cli("info " + f.q("rig.glb") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["cages"].size(), 1u);
  EXPECT_EQ(j["cages"][0]["method"], "mvc");
  EXPECT_EQ(j["meshes"][j["cages"][0]["cage_mesh"].get<int>()]["morph_targets"], 2);

  // Halfway, the cage is the average of the keys: an affine map too, (A + I)/2, b/2.
  const Eigen::Matrix3d Ah = 0.5 * (A + Eigen::Matrix3d::Identity());
  const CagePoints expected = (f.mesh.positions * Ah.transpose()).rowwise() + 0.5 * b.transpose();
  const double diag = (expected.colwise().maxCoeff() - expected.colwise().minCoeff()).norm();
  r = test::run_cli("pose " + f.q("rig.glb") + " --time 1 --json --out " + f.q("posed.obj"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["meshes"][0]["node"], 0);  // the rig's mesh node; node 1 is its cage
  const auto& pos = j["meshes"][0]["primitives"][0]["positions"];
  ASSERT_EQ(pos.size(), static_cast<size_t>(3 * f.mesh.positions.rows()));
  double worst = 0;
  for (Eigen::Index v = 0; v < f.mesh.positions.rows(); ++v)
    worst = std::max(
        worst, (Eigen::Vector3d(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]) - expected.row(v).transpose()).norm());
  EXPECT_LT(worst, 1e-5 * diag);
  EXPECT_TRUE(test::fs::exists(f.path("posed.obj")));
}

TEST(CageCli, RigOptionMistakesAreUsageErrors) {
  Files f;
  const std::string base = "cage " + f.q("mesh.obj") + " --cage " + f.q("cage.obj");
  for (const std::string& args :
       {base + " --key 1=" + f.q("cage.obj") + " --key 0.5=" + f.q("cage.obj") + " --out " +
            f.q("rig.glb"),                                                         // decreasing
        base + " --key x=" + f.q("cage.obj") + " --out " + f.q("rig.glb"),          // not a time
        base + " --key " + f.q("cage.obj") + " --out " + f.q("rig.glb"),            // no '='
        base + " --deformed-cage " + f.q("cage.obj") + " --out " + f.q("rig.glb"),  // obj-only option
        base + " --sparsify 1e-3 --out " + f.q("rig.glb"),
        base + " --out " + f.q("out.obj"),  // needs --deformed-cage
        base + " --key 0=" + f.q("cage.obj") + " --deformed-cage " + f.q("cage.obj") + " --out " + f.q("out.obj"),
        base + " --deformed-cage " + f.q("cage.obj") + " --out " + f.q("out.ply")}) {
    const auto r = test::run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  }
  EXPECT_TRUE(f.dir.list() == (std::vector<std::string>{"cage.obj", "mesh.obj"}));
  // A key cage with another topology is an input error naming its line.
  ObjMesh other = f.cage;
  std::swap(other.triangles[0], other.triangles[1]);
  save_obj(other, f.path("other.obj"));
  const auto r = test::run_cli(base + " --key 0=" + f.q("other.obj") + " --out " + f.q("rig.glb"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(test::contains(r.err, "other.obj: line ")) << r.err;
  EXPECT_FALSE(test::fs::exists(f.path("rig.glb")));
}

}  // namespace
}  // namespace animkit
