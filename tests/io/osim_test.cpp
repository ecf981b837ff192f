// The XML reader and the OpenSim model reader: what they accept, and bad input named by line.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../test_support.h"
#include "animkit/core/error.h"
#include "animkit/io/osim.h"
#include "animkit/io/xml.h"
#include "animkit/skeleton/skeleton.h"

using namespace animkit;

namespace {

std::string xml_error(const std::string& text) {
  try {
    parse_xml(text.data(), text.size(), "t.xml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string osim_error(const std::string& text) {
  try {
    const OsimModel m = parse_osim(text.data(), text.size(), "m.osim");
    const Scene s = osim_to_scene(m, "m.osim");
    osim_marker_placements(m, s.skeleton, "m.osim");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A two-body model: ground → a (free, at 0.1 up) → b (hinge at 1 along a's x, its frame M
// 0.5 along b's y and turned 90° about z in b), one marker on b.
std::string model(const std::string& b_parent = "/bodyset/b",
                  const std::string& knee_function = "<Constant><value>0</value></Constant>") {
  return R"(<?xml version="1.0" encoding="UTF-8" ?>
<!-- a comment -->
<OpenSimDocument Version="40000"><Model name="two">
 <BodySet name="bodyset"><objects><Body name="a"/><Body name="b"></Body></objects></BodySet>
 <JointSet name="jointset"><objects>
  <FreeJoint name="ground_a"><socket_parent_frame>g</socket_parent_frame>
   <socket_child_frame>/bodyset/a</socket_child_frame>
   <frames><PhysicalOffsetFrame name="g"><socket_parent>/ground</socket_parent><translation>0 0.1 0</translation>
    <orientation>0 0 0</orientation></PhysicalOffsetFrame></frames>
  </FreeJoint>
  <CustomJoint name="a_b"><socket_parent_frame>a_off</socket_parent_frame><socket_child_frame>b_off</socket_child_frame>
   <coordinates><Coordinate name="k"><default_value>0</default_value></Coordinate></coordinates>
   <frames>
    <PhysicalOffsetFrame name="a_off"><socket_parent>/bodyset/a</socket_parent><translation>1 0 0</translation>
     <orientation>0 0 0</orientation></PhysicalOffsetFrame>
    <PhysicalOffsetFrame name="b_off"><socket_parent>)" +
         b_parent +
         R"(</socket_parent><translation>0 0.5 0</translation>
     <orientation>0 0 1.5707963267948966</orientation></PhysicalOffsetFrame>
   </frames>
   <SpatialTransform>
    <TransformAxis name="rotation1"><coordinates>k</coordinates><axis>0 0 1</axis>
     <LinearFunction><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
    <TransformAxis name="translation2"><coordinates>k</coordinates><axis>0 1 0</axis>)" +
         knee_function + R"(</TransformAxis>
   </SpatialTransform>
  </CustomJoint>
 </objects></JointSet>
 <MarkerSet name="markerset"><objects><Marker name="m1"><socket_parent_frame>/bodyset/b</socket_parent_frame>
  <location>0 1 0</location></Marker></objects></MarkerSet>
</Model></OpenSimDocument>
)";
}

}  // namespace

TEST(Xml, ParsesElementsAttributesTextAndReferences) {
  const std::string t =
      "<?xml version=\"1.0\"?>\n<!DOCTYPE x>\n<r a=\"1\" b='two &amp; 3'>\n <c>x &lt; y &#65;&#x42;</c><!-- no -->"
      "<d/><![CDATA[<raw>]]></r>\n";
  const XmlNode r = parse_xml(t.data(), t.size(), "t.xml");
  EXPECT_EQ(r.name, "r");
  ASSERT_NE(r.attribute("b"), nullptr);
  EXPECT_EQ(*r.attribute("b"), "two & 3");
  ASSERT_EQ(r.children.size(), 2u);
  EXPECT_EQ(r.children[0].text, "x < y AB");
  EXPECT_EQ(r.children[0].line, 4);
  EXPECT_NE(r.text.find("<raw>"), std::string::npos);
  EXPECT_EQ(r.child("d")->children.size(), 0u);
}

TEST(Xml, MalformedInputIsNamedByLine) {
  EXPECT_NE(xml_error("<a>\n<b></a>").find("line 2: </a> closes <b>"), std::string::npos);
  EXPECT_NE(xml_error("<a>\n\n<b>").find("is not closed"), std::string::npos);
  EXPECT_NE(xml_error("<a x=1/>").find("must be quoted"), std::string::npos);
  EXPECT_NE(xml_error("<a>&nope;</a>").find("unknown entity"), std::string::npos);
  EXPECT_NE(xml_error("<a>&#0;</a>").find("bad character reference"), std::string::npos);
  EXPECT_NE(xml_error("<a/><b/>").find("content after the root"), std::string::npos);
  EXPECT_NE(xml_error("").find("no root element"), std::string::npos);
  EXPECT_NE(xml_error("<a><!-- open").find("unterminated comment"), std::string::npos);
  std::string deep;
  for (int i = 0; i < 300; ++i) deep += "<x>";
  EXPECT_NE(xml_error(deep).find("nest deeper"), std::string::npos);
}

TEST(Osim, ReadsTheBodyTreeJointFramesAndMarkers) {
  const std::string t = model();
  const OsimModel m = parse_osim(t.data(), t.size(), "m.osim");
  ASSERT_EQ(m.joints.size(), 2u);
  const Scene s = osim_to_scene(m, "m.osim");
  const Skeleton& sk = s.skeleton;
  ASSERT_EQ(sk.size(), 2);
  EXPECT_EQ(sk.names[0], "a");
  EXPECT_EQ(sk.parents[1], 0);
  // b's joint frame M in a's frame: F = 1 along x (M at F at the default coordinate).
  const std::vector<Mat4> world = rest_model_matrices(sk);
  EXPECT_NEAR(world[1](0, 3), 1.0, 1e-6);
  EXPECT_NEAR(world[1](1, 3), 0.1, 1e-6);
  // The marker at (0, 1, 0) in b: in M (0.5 up b's y, turned 90° about z) it is (0.5, 0, 0).
  const std::vector<OsimMarkerPlacement> p = osim_marker_placements(m, sk, "m.osim");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].joint, 1);
  EXPECT_NEAR((p[0].offset - Eigen::Vector3d(0.5, 0, 0)).norm(), 0, 1e-9) << p[0].offset.transpose();
  // World: M's origin (1, 0.1, 0) plus M's rotation (90° about z from a's frame... the rest
  // rotation of M in a is F · X_FM = identity, so M's axes are the world's) times the offset.
  const Eigen::Vector3d w =
      world[1].block<3, 3>(0, 0).cast<double>() * p[0].offset + world[1].block<3, 1>(0, 3).cast<double>();
  EXPECT_NEAR((w - Eigen::Vector3d(1.5, 0.1, 0)).norm(), 0, 1e-6);
  // A coupled translation (a spline of the coordinate) is evaluated at the default value.
  const std::string spline =
      model("/bodyset/b",
            "<MultiplierFunction><function><SimmSpline><x>-1 0 1</x><y>0.25 0.5 0.75</y></SimmSpline></function>"
            "<scale>2</scale></MultiplierFunction>");
  const OsimModel ms = parse_osim(spline.data(), spline.size(), "m.osim");
  EXPECT_NEAR(ms.joints[1].default_motion.translation().y(), 1.0, 1e-9);
}

TEST(Osim, BadModelsAreNamedByLine) {
  EXPECT_NE(osim_error("<Model/>").find("not an OpenSim document"), std::string::npos);
  EXPECT_NE(osim_error("<OpenSimDocument Version=\"30000\"><Model/></OpenSimDocument>").find("only OpenSim 4"),
            std::string::npos);
  EXPECT_NE(osim_error(model("/bodyset/nobody")).find("names body \"nobody\""), std::string::npos);
  EXPECT_NE(osim_error(model("elsewhere")).find("is not /ground or /bodyset/BODY"), std::string::npos);
  EXPECT_NE(osim_error(model("/bodyset/b", "<Polynomial/>")).find("Polynomial is not supported"), std::string::npos);
  EXPECT_NE(osim_error(model("/bodyset/b", "<SimmSpline><x>0 0</x><y>1 2</y></SimmSpline>")).find("<x> must increase"),
            std::string::npos);
  std::string nan = model();
  nan.replace(nan.find("<location>0 1 0"), 15, "<location>0 nan 0");
  EXPECT_NE(osim_error(nan).find("\"nan\" is not a finite number"), std::string::npos);
  EXPECT_NE(osim_error(nan).find("line "), std::string::npos);
}

TEST(Osim, RealModelsLoad) {
  for (const char* f : {"hamner_running/subject02_registered.osim", "gait2354_walk/subject01_simbody.osim",
                        "arm26/arm26.osim", "gait2354_walk/gait10dof18musc_subject01.osim"}) {
    const std::string path = test::shared_path(std::string("data/markers/opensim/") + f);
    const OsimModel m = load_osim(path);
    const Scene s = osim_to_scene(m, path);
    EXPECT_GT(s.skeleton.size(), 1) << f;
    EXPECT_EQ(osim_marker_placements(m, s.skeleton, path).size(), m.markers.size()) << f;
  }
}
