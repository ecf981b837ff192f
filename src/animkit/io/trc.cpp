#include "animkit/io/trc.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string_view>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/text.h"

namespace animkit {
namespace {

// Splits one line at tabs (TRC's separator), keeping empty cells; trailing '\r' removed.
void split_tabs(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  size_t b = 0;
  while (true) {
    const size_t e = line.find('\t', b);
    cells.push_back(line.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool number(std::string_view s, double* v) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(*v);
}

// A declared count as the file wrote it ("120", "1e+30"), without an integer conversion.
std::string format_count(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

MarkerTrajectories parse_trc(const char* text, size_t size, const std::string& name) {
  TextLines lines(text, size);
  auto fail = [&](int line, const std::string& what) -> void {
    throw InputError(name, "line " + std::to_string(line), what);
  };
  std::string_view l;
  std::vector<std::string_view> cells, keys;
  if (!lines.next(&l) || l.rfind("PathFileType", 0) != 0) fail(1, "not a TRC file (expected \"PathFileType\" first)");
  if (!lines.next(&l)) fail(2, "missing the DataRate/NumFrames header line");
  split_tabs(l, keys);
  if (!lines.next(&l)) fail(3, "missing the header values line");
  split_tabs(l, cells);
  double rate = 0, frames_declared = -1, markers_declared = -1;
  std::string units = "mm";
  for (size_t k = 0; k < keys.size() && k < cells.size(); ++k) {
    const std::string_view key = trim(keys[k]);
    double v;
    if (key == "DataRate" && number(cells[k], &v))
      rate = v;
    else if (key == "NumFrames" && number(cells[k], &v))
      frames_declared = v;
    else if (key == "NumMarkers" && number(cells[k], &v))
      markers_declared = v;
    else if (key == "Units")
      units = std::string(trim(cells[k]));
  }
  if (!(rate > 0)) fail(3, "DataRate must be a positive number");
  const double unit = metres_per_unit(units);
  if (unit == 0) fail(3, "Units \"" + units + "\" is not mm, cm, m or in");
  if (!lines.next(&l)) fail(4, "missing the marker-name line");
  split_tabs(l, cells);
  MarkerTrajectories m;
  m.rate = rate;
  m.source_units = units;
  // "Frame#  Time  NAME1  ''  ''  NAME2 ..." : names every third column from column 2.
  LegacyTextReport legacy(name);
  for (size_t k = 2; k < cells.size(); k += 3) {
    const std::string_view n = trim(cells[k]);
    if (n.empty()) continue;  // trailing tabs
    m.names.push_back(legacy(n, "line 4, column " + std::to_string(k + 1)));
  }
  // Compared as doubles: a declared count is only advice, and converting a huge one to an integer is undefined.
  if (markers_declared >= 0 && markers_declared != static_cast<double>(m.names.size()))
    warn(name + ": line 3: NumMarkers " + format_count(markers_declared) + " but line 4 names " +
         std::to_string(m.names.size()) + " markers; using the names");
  if (m.names.empty()) fail(4, "no marker names");
  if (!lines.next(&l)) fail(5, "missing the X1 Y1 Z1 line");
  const int nm = m.marker_count();
  std::vector<double> rows;
  std::vector<char> ok;
  int first_frame = -1, frames = 0;
  while (lines.next(&l)) {
    split_tabs(l, cells);
    bool blank = true;
    for (auto c : cells) blank &= trim(c).empty();
    if (blank) continue;
    double fr, t;
    if (!number(cells[0], &fr)) fail(lines.number(), "Frame# \"" + std::string(trim(cells[0])) + "\" is not a number");
    if (cells.size() < 2 || !number(cells[1], &t)) fail(lines.number(), "Time is missing or not a number");
    if (!(fr >= -1e9 && fr <= 1e9)) fail(lines.number(), "Frame# " + std::string(trim(cells[0])) + " is out of range");
    if (first_frame < 0) first_frame = static_cast<int>(fr);
    // A frame keeps a slot per named marker even where its line is short: the slots stay within
    // a small multiple of the bytes read (a few bytes of text cannot make a million markers'
    // worth of frames).
    if ((static_cast<double>(frames) + 1) * nm > static_cast<double>(size) + 65536)
      fail(lines.number(), "the frame lines are far shorter than the " + std::to_string(nm) +
                               " markers named on line 4 need (animkit keeps at most one marker slot per byte read)");
    // Cells beyond the markers must be empty (trailing tabs are common).
    for (size_t k = 2 + 3 * static_cast<size_t>(nm); k < cells.size(); ++k)
      if (!trim(cells[k]).empty())
        fail(lines.number(), "more values than the " + std::to_string(nm) + " markers named on line 4 (column " +
                                 std::to_string(k + 1) + ")");
    for (int i = 0; i < nm; ++i) {
      double xyz[3];
      int present = 0;
      for (int c = 0; c < 3; ++c) {
        const size_t k = 2 + 3 * static_cast<size_t>(i) + c;
        if (k < cells.size() && !trim(cells[k]).empty()) {
          if (!number(cells[k], &xyz[c]))
            fail(lines.number(), "column " + std::to_string(k + 1) + " (" + m.names[i] + ") \"" +
                                     std::string(trim(cells[k])) + "\" is not a finite number");
          ++present;
        }
      }
      if (present != 0 && present != 3)
        fail(lines.number(), "marker " + m.names[i] + " has " + std::to_string(present) + " of 3 coordinates");
      const bool valid = present == 3;
      ok.push_back(valid);
      for (int c = 0; c < 3; ++c) rows.push_back(valid ? xyz[c] * unit : std::numeric_limits<double>::quiet_NaN());
    }
    ++frames;
  }
  if (frames_declared >= 0 && frames_declared != static_cast<double>(frames))
    warn(name + ": NumFrames " + format_count(frames_declared) + " but " + std::to_string(frames) +
         " frame lines follow; using " + std::to_string(frames));
  m.first_frame = first_frame < 0 ? 1 : first_frame;
  m.positions.resize(frames, 3 * nm);
  m.valid.resize(frames, nm);
  for (int f = 0; f < frames; ++f)
    for (int i = 0; i < nm; ++i) {
      m.valid(f, i) = ok[static_cast<size_t>(f) * nm + i];
      for (int c = 0; c < 3; ++c) m.positions(f, 3 * i + c) = rows[(static_cast<size_t>(f) * nm + i) * 3 + c];
    }
  return m;
}

MarkerTrajectories load_trc(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_trc(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

std::string format_trc(const MarkerTrajectories& m, const std::string& file_name) {
  std::string out = "PathFileType\t4\t(X/Y/Z)\t" + file_name + "\n";
  out += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.6g\t%.6g\t%d\t%d\tmm\t%.6g\t%d\t%d\n", m.rate, m.rate, m.frame_count(),
                m.marker_count(), m.rate, m.first_frame, m.frame_count());
  out += buf;
  out += "Frame#\tTime";
  for (const std::string& n : m.names) out += "\t" + n + "\t\t";
  out += "\n\t";
  for (int i = 1; i <= m.marker_count(); ++i)
    out += "\tX" + std::to_string(i) + "\tY" + std::to_string(i) + "\tZ" + std::to_string(i);
  out += "\n\n";
  for (int f = 0; f < m.frame_count(); ++f) {
    std::snprintf(buf, sizeof buf, "%d\t%.6f", m.first_frame + f, f / m.rate);
    out += buf;
    for (int i = 0; i < m.marker_count(); ++i) {
      if (!m.valid(f, i)) {
        out += "\t\t\t";
        continue;
      }
      std::snprintf(buf, sizeof buf, "\t%.6f\t%.6f\t%.6f", m.positions(f, 3 * i) * 1000,
                    m.positions(f, 3 * i + 1) * 1000, m.positions(f, 3 * i + 2) * 1000);
      out += buf;
    }
    out += "\n";
  }
  return out;
}

void save_trc(const MarkerTrajectories& m, const std::string& path) {
  const std::string text = format_trc(m, std::filesystem::path(path).filename().string());
  write_file_atomic(path, [&](std::ostream& o) { o.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

}  // namespace animkit
