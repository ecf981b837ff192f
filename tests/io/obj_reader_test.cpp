// The OBJ reader: geometry statements, face reference forms, errors with line numbers, and
// the writer/reader round trip.
#include <gtest/gtest.h>

#include "../test_support.h"
#include "animkit/io/obj.h"

namespace animkit {
namespace {

ObjMesh parse(const std::string& text) { return parse_obj(text.data(), text.size(), "t.obj"); }

TEST(ObjReader, ReadsVerticesAndFanTriangulatesFaces) {
  const ObjMesh m = parse(
      "# a quad and a triangle\n"
      "mtllib x.mtl\no thing\nv 0 0 0\nv 1 0 0 1.0\nv 1 1 0\r\nv 0 1 0\nvn 0 0 1\nvt 0 0\n"
      "g side\ns off\nusemtl red\n"
      "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
      "f -4//1 -2//1 -1//1   # relative references\n"
      "v 2 2 \\\n 2\n"
      "f 5 1 2\n");
  ASSERT_EQ(m.positions.rows(), 5);
  EXPECT_EQ(m.positions(1, 0), 1.0);
  EXPECT_EQ(m.positions.row(4), Eigen::RowVector3d(2, 2, 2));
  ASSERT_EQ(m.triangle_count(), 4u);
  EXPECT_EQ(m.triangles, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 2, 3, 4, 0, 1}));
  EXPECT_EQ(m.triangle_lines, (std::vector<int>{13, 13, 14, 17}));
}

TEST(ObjReader, ErrorsNameTheLine) {
  test::expect_input_error([] { parse("v 0 0 0\nv 1 x 0\n"); }, {"t.obj", "line 2", "\"x\" is not a finite number"});
  test::expect_input_error([] { parse("v 0 0\n"); }, {"line 1", "3 coordinates"});
  test::expect_input_error([] { parse("v 0 0 0\nv 1 0 0\nf 1 2\n"); }, {"line 3", "at least 3"});
  test::expect_input_error([] { parse("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n"); },
                           {"line 5", "vertex 4 does not exist"});
  test::expect_input_error([] { parse("v 0 0 0\nf 1 -2 1\n"); }, {"line 2", "vertex -2"});
  test::expect_input_error([] { parse("v 0 0 0\nf 0 1 1\n"); }, {"line 2", "\"0\" is not a vertex reference"});
  test::expect_input_error([] { parse("v 1e999 0 0\n"); }, {"line 1", "not a finite number"});
  test::expect_input_error([] { parse("v 0 0 0\nf 1 1 99999999999999999999999\n"); },
                           {"line 2", "not a vertex reference"});
  test::WarningCapture w;
  EXPECT_NO_THROW(parse("curv 0 1 2\nv 0 0 0\n"));
  ASSERT_EQ(w.messages().size(), 1u);
  EXPECT_TRUE(test::contains(w.messages()[0], "line 1")) << w.messages()[0];
}

TEST(ObjReader, RoundTripIsExact) {
  ObjMesh m;
  m.positions.resize(4, 3);
  m.positions << 0.1, 1.0 / 3, -2e-300, 1e10, 0, 7, 3.14159, 2.71828, 1.41421, -0.0, 5, 6;
  m.triangles = {0, 1, 2, 0, 2, 3};
  test::TempDir d;
  save_obj(m, d.file("m.obj"));
  const ObjMesh back = load_obj(d.file("m.obj"));
  EXPECT_EQ(back.positions, m.positions);
  EXPECT_EQ(back.triangles, m.triangles);
  test::expect_input_error([&] { load_obj(d.file("missing.obj")); }, {"missing.obj", "cannot open"});
}

}  // namespace
}  // namespace animkit
