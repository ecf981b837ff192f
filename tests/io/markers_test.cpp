// C3D and TRC readers (real files from several capture systems), the TRC writer, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/io/c3d.h"
#include "animkit/io/trc.h"

using namespace animkit;

namespace {
const std::string kMarkers = std::string(ANIMKIT_SHARED_DIR) + "/data/markers/";

int gaps(const MarkerTrajectories& m) {
  int n = 0;
  for (int i = 0; i < m.marker_count(); ++i) n += m.missing(i);
  return n;
}

std::string c3d_error(std::vector<unsigned char> bytes) {
  try {
    parse_c3d(bytes.data(), bytes.size(), "bad.c3d");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

struct QuietWarnings {
  static inline int count = 0;
  QuietWarnings() { count = 0; }
  ScopedWarningHandler scope{[](const std::string&) { ++count; }};
};
}  // namespace

TEST(C3d, CmuTakeMatchesTheManifest) {
  const C3dFile c = load_c3d(kMarkers + "cmu_01_01/01_01.c3d");
  EXPECT_EQ(c.processor, 'I');
  EXPECT_EQ(c.markers.marker_count(), 42);
  EXPECT_EQ(c.markers.frame_count(), 2751);
  EXPECT_EQ(c.markers.first_frame, 40);
  EXPECT_DOUBLE_EQ(c.markers.rate, 120.0);
  EXPECT_LT(c.scale, 0);             // float data
  EXPECT_EQ(gaps(c.markers), 2773);  // samples with negative residual
  EXPECT_GE(c.markers.find("LFWT"), 0);
  EXPECT_GE(c.markers.find("RBAC-1"), 0);
  // Metres: a standing person's markers lie within a few metres of the origin and the pelvis
  // markers about a metre above the floor (C3D is Z-up here).
  const int lfwt = c.markers.find("LFWT");
  for (int f = 0; f < c.markers.frame_count(); f += 100)
    if (c.markers.valid(f, lfwt)) {
      EXPECT_GT(c.markers.at(f, lfwt).z(), 0.6);
      EXPECT_LT(c.markers.at(f, lfwt).z(), 1.4);
    }
}

TEST(C3d, VendorsAndProcessorFormats) {
  QuietWarnings quiet;
  const C3dFile vicon = load_c3d(kMarkers + "c3d/Vicon.c3d");
  EXPECT_EQ(vicon.markers.marker_count(), 51);
  EXPECT_EQ(vicon.markers.frame_count(), 580);
  EXPECT_DOUBLE_EQ(vicon.markers.rate, 100.0);
  EXPECT_EQ(gaps(vicon.markers), 305);
  EXPECT_GT(vicon.analog_per_frame, 0);  // analog data present and skipped
  const C3dFile q = load_c3d(kMarkers + "c3d/Qualisys.c3d");
  EXPECT_EQ(q.markers.marker_count(), 55);
  EXPECT_EQ(q.markers.frame_count(), 340);
  EXPECT_EQ(q.markers.first_frame, 705);
  EXPECT_EQ(gaps(q.markers), 0);
  const C3dFile bts = load_c3d(kMarkers + "c3d/BTS.c3d");
  EXPECT_EQ(bts.markers.marker_count(), 22);
  EXPECT_EQ(gaps(bts.markers), 7661);
  EXPECT_GE(bts.markers.find("r should"), 0);                           // labels with spaces
  const C3dFile dec = load_c3d(kMarkers + "c3d/read_NOTworking2.c3d");  // DEC, int16, DATA_START = 0
  EXPECT_EQ(dec.processor, 'D');
  EXPECT_GT(dec.scale, 0);
  EXPECT_EQ(dec.markers.marker_count(), 23);
  EXPECT_EQ(dec.markers.frame_count(), 670);
  EXPECT_DOUBLE_EQ(dec.markers.rate, 25.0);
  // Plausible data (the DEC float decoding of the scale and rate is right): coordinates of a
  // lab within ±10 m.
  double worst = 0;
  for (int f = 0; f < dec.markers.frame_count(); ++f)
    for (int i = 0; i < dec.markers.marker_count(); ++i)
      if (dec.markers.valid(f, i)) worst = std::max(worst, dec.markers.at(f, i).cwiseAbs().maxCoeff());
  EXPECT_GT(worst, 0.1);
  EXPECT_LT(worst, 10.0);
  const C3dFile fp = load_c3d(kMarkers + "c3d/FP_Type3.c3d");
  EXPECT_EQ(fp.markers.frame_count(), 2);
  EXPECT_EQ(fp.markers.marker_count(), 34);
  const C3dFile none = load_c3d(kMarkers + "c3d/C3DRotationExample.c3d");
  EXPECT_EQ(none.markers.marker_count(), 0);
}

TEST(C3d, TruncatedDataIsReadUpToTheEndWithAWarning) {
  QuietWarnings quiet;
  const C3dFile o = load_c3d(kMarkers + "c3d/Optotrak.c3d");  // header says 1149 frames, holds 29
  EXPECT_EQ(o.markers.frame_count(), 29);
  EXPECT_EQ(o.markers.marker_count(), 54);
  EXPECT_GE(QuietWarnings::count, 1);
}

TEST(C3d, BadInputNamesTheByte) {
  std::vector<unsigned char> good = read_file_bytes(kMarkers + "c3d/FP_Type3.c3d");
  EXPECT_NE(c3d_error({}).find("byte 0: truncated"), std::string::npos);
  EXPECT_NE(c3d_error(std::vector<unsigned char>(good.begin(), good.begin() + 300)).find("truncated"),
            std::string::npos);
  auto magic = good;
  magic[1] = 0x51;
  EXPECT_NE(c3d_error(magic).find("byte 1: not a C3D file"), std::string::npos);
  auto proc = good;
  proc[(good[0] - 1) * 512 + 3] = 99;
  EXPECT_NE(c3d_error(proc).find("unknown processor type 99"), std::string::npos);
  auto past = good;
  past[0] = 200;  // parameter section far past the end
  EXPECT_NE(c3d_error(past).find("truncated"), std::string::npos);
  auto rate = good;
  std::memset(&rate[20], 0, 4);  // header rate 0 (POINT:RATE may still override: remove it too)
  const std::string r = c3d_error(rate);
  if (!r.empty()) EXPECT_NE(r.find("rate"), std::string::npos);
  // Every truncation of a real file is an error or a clean read, never a crash.
  for (size_t cut = 0; cut < good.size(); cut += 97) {
    std::vector<unsigned char> part(good.begin(), good.begin() + cut);
    QuietWarnings quiet;
    try {
      parse_c3d(part.data(), part.size(), "cut.c3d");
    } catch (const InputError&) {
    }
  }
}

TEST(Trc, OpenSimFiles) {
  QuietWarnings quiet;
  const MarkerTrajectories w = load_trc(kMarkers + "opensim/gait2354_walk/subject01_walk1.trc");
  EXPECT_EQ(w.marker_count(), 41);
  EXPECT_EQ(w.frame_count(), 151);
  EXPECT_DOUBLE_EQ(w.rate, 60.0);
  EXPECT_EQ(w.names[0], "R.ASIS");
  EXPECT_NEAR(w.at(0, 0).x(), 0.61724762, 1e-9);                                                     // 617.247620 mm
  const MarkerTrajectories r = load_trc(kMarkers + "opensim/hamner_running/subject02_running.trc");  // trailing tabs
  EXPECT_EQ(r.marker_count(), 41);
  EXPECT_EQ(r.frame_count(), 600);
  const MarkerTrajectories a = load_trc(kMarkers + "opensim/arm26/arm26_elbow_flex.trc");
  EXPECT_EQ(a.marker_count(), 3);
  EXPECT_EQ(a.frame_count(), 121);
}

TEST(Trc, WriteReadRoundTripKeepsGaps) {
  MarkerTrajectories m = load_trc(kMarkers + "opensim/gait2354_walk/subject01_walk1.trc");
  m.valid(3, 2) = false;
  m.positions.block<1, 3>(3, 6).setConstant(std::nan(""));
  const std::string text = format_trc(m, "x.trc");
  const MarkerTrajectories b = parse_trc(text.data(), text.size(), "x.trc");
  ASSERT_EQ(b.frame_count(), m.frame_count());
  ASSERT_EQ(b.names, m.names);
  EXPECT_FALSE(b.valid(3, 2));
  EXPECT_TRUE(b.valid(4, 2));
  double worst = 0;
  for (int f = 0; f < m.frame_count(); ++f)
    for (int i = 0; i < m.marker_count(); ++i)
      if (m.valid(f, i)) worst = std::max(worst, (m.at(f, i) - b.at(f, i)).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, 1e-9);  // written in mm with 6 decimals
}

TEST(Trc, BadInputNamesTheLine) {
  auto err = [](const std::string& t) {
    try {
      parse_trc(t.data(), t.size(), "bad.trc");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head =
      "PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n60\t60\t1\t1\tmm\n"
      "Frame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\n";
  EXPECT_EQ(err(head + "1\t0\t1\t2\t3\n"), "");
  EXPECT_NE(err("hello\n").find("line 1: not a TRC file"), std::string::npos);
  EXPECT_NE(err(head + "1\t0\t1\tabc\t3\n").find("line 7: column 4 (A) \"abc\""), std::string::npos);
  EXPECT_NE(err(head + "1\t0\t1\t2\n").find("line 7: marker A has 2 of 3"), std::string::npos);
  EXPECT_NE(err(head + "1\t0\t1\t2\t3\t4\n").find("line 7: more values"), std::string::npos);
  std::string zero = head;
  zero.replace(zero.find("60\t60"), 2, "0");
  EXPECT_NE(err(zero + "1\t0\t1\t2\t3\n").find("DataRate"), std::string::npos);
  // Declared counts far beyond any integer type are only advice (found by the fuzzer: the conversion was undefined).
  std::string huge = head;
  huge.replace(huge.find("60\t60\t1\t1"), 9, "60\t60\t1e30\t1e300");
  huge += "1\t0\t1\t2\t3\n";
  EXPECT_EQ(err(huge), "");
  EXPECT_EQ(parse_trc(huge.data(), huge.size(), "huge.trc").frame_count(), 1);
  std::string nan = head + "1\t0\t1\tnan\t3\n";
  EXPECT_NE(err(nan).find("not a finite number"), std::string::npos);
}
