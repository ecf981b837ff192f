// The cage-weights file: round trip, float deformation from the loaded weights, bad files.
#include <gtest/gtest.h>

#include "../deform/cage_test_util.h"
#include "../test_support.h"
#include "animkit/deform/cage_deformer.h"
#include "animkit/deform/mesh_data.h"
#include "animkit/io/cage_weights.h"

namespace animkit {
namespace {

using test::cesium_in_box;
using test::diagonal;
using test::Rig;

TEST(CageWeights, FileRoundTripAndFloatDeformation) {
  const Rig r = cesium_in_box(2);
  const CageWeights w = compute_cage_weights(r.cage, r.faces, r.mesh, CageMethod::Green);
  test::TempDir dir;
  save_cage_weights(w, dir.file("w.bin"));
  const CageWeights back = load_cage_weights(dir.file("w.bin"));
  EXPECT_EQ(back.method, CageMethod::Green);
  EXPECT_EQ(back.cage_faces, r.faces.rows());
  EXPECT_EQ(back.points(), r.mesh.rows());
  EXPECT_EQ((CageWeightMatrix(back.sparse) - w.dense).cwiseAbs().maxCoeff(), 0.0);
  // Float copy: the mesh moves as in double, to float precision.
  const CageWeightsF wf = to_float(w);
  CagePoints controls;
  cage_controls(w.method, r.cage, r.cage * 2.0, r.faces, controls);
  Points out;
  deform_with_cage(wf, Points(controls.cast<float>()), out);
  EXPECT_LT((out.cast<double>() - r.mesh * 2.0).cwiseAbs().maxCoeff(), 1e-5 * diagonal(r.mesh));
  // A truncated or foreign file is an error naming the byte.
  const auto bytes = test::read_bytes(dir.file("w.bin"));
  test::write_bytes(dir.file("cut.bin"), bytes.data(), bytes.size() / 2);
  test::expect_input_error([&] { load_cage_weights(dir.file("cut.bin")); }, {"cut.bin", "byte"});
  test::write_text(dir.file("foreign.bin"), "not a weights file at all");
  test::expect_input_error([&] { load_cage_weights(dir.file("foreign.bin")); },
                           {"byte 0", "not an animkit cage weights file"});
}

}  // namespace
}  // namespace animkit
