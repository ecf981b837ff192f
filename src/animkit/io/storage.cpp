#include "animkit/io/storage.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/text.h"

namespace animkit {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t'; }

// The cells of a line split at tabs and spaces (OpenSim writes tabs; hand-edited files mix).
void split(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i >= line.size()) break;
    size_t e = i;
    while (e < line.size() && !is_space(line[e])) ++e;
    cells.push_back(line.substr(i, e - i));
    i = e;
  }
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace

StorageTable parse_storage(const char* text, size_t size, const std::string& file) {
  TextLines lines(text, size);
  auto fail = [&](int line, const std::string& what) -> void {
    throw InputError(file, "line " + std::to_string(line), what);
  };
  StorageTable t;
  std::string_view l;
  bool ended = false, first = true;
  LegacyTextReport legacy(file);
  while (lines.next(&l)) {
    const std::string_view s = trim(l);
    if (s == "endheader") {
      ended = true;
      break;
    }
    if (first) t.name = legacy(s, "line 1"), first = false;
    const size_t eq = s.find('=');
    if (eq == std::string_view::npos) continue;  // free text (OpenSim's "Units are S.I. units ...")
    const std::string_view key = trim(s.substr(0, eq)), value = trim(s.substr(eq + 1));
    if (key == "inDegrees") {
      if (value != "yes" && value != "no") fail(lines.number(), "inDegrees must be yes or no, not " + quoted_token(value));
      t.in_degrees = value == "yes";
    }
  }
  if (!ended) fail(lines.number(), "no \"endheader\" line: not an OpenSim table (.mot, .sto)");
  std::vector<std::string_view> cells;
  if (!lines.next(&l)) fail(lines.number() + 1, "no column labels after endheader");
  split(l, cells);
  if (cells.empty() || cells[0] != "time")
    fail(lines.number(), "the first column must be \"time\", not " + (cells.empty() ? std::string("nothing") : quoted_token(cells[0])));
  const int label_line = lines.number();
  for (size_t k = 1; k < cells.size(); ++k) t.labels.push_back(legacy(cells[k], "line " + std::to_string(label_line)));
  const size_t columns = t.labels.size() + 1;
  // Every cell takes at least two bytes (a digit and a separator): the numbers kept never
  // outnumber half the file's bytes, whatever the header's nRows says.
  std::vector<double> values;
  values.reserve(std::min<size_t>(lines.remaining() / 2, size_t(1) << 24));
  while (lines.next(&l)) {
    split(l, cells);
    if (cells.empty()) continue;
    if (cells.size() != columns)
      fail(lines.number(), std::to_string(cells.size()) + " numbers where the labels name " + std::to_string(columns));
    for (size_t k = 0; k < columns; ++k) {
      std::string_view c = cells[k];
      if (!c.empty() && c.front() == '+') c.remove_prefix(1);
      double v;
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
      if (r.ec != std::errc() || r.ptr != c.data() + c.size() || !std::isfinite(v))
        fail(lines.number(), "column " + std::to_string(k + 1) + " (" + (k == 0 ? std::string("time") : t.labels[k - 1]) +
                                 "): " + quoted_token(cells[k]) + " is not a finite number");
      if (k == 0) {
        if (!t.times.empty() && !(v > t.times.back()))
          fail(lines.number(), "time " + quoted_token(cells[k]) + " does not come after the row before's");
        t.times.push_back(v);
      } else {
        values.push_back(v);
      }
    }
  }
  if (t.times.empty()) fail(lines.number(), "the table has no rows");
  t.values = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), static_cast<Eigen::Index>(t.times.size()), static_cast<Eigen::Index>(t.labels.size()));
  return t;
}

StorageTable load_storage(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_storage(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

std::string storage_text(const StorageTable& t) {
  std::string out = (t.name.empty() ? std::string("Coordinates") : t.name) + "\nversion=1\nnRows=" +
                    std::to_string(t.times.size()) + "\nnColumns=" + std::to_string(t.labels.size() + 1) +
                    "\ninDegrees=" + (t.in_degrees ? "yes" : "no") + "\nendheader\ntime";
  for (const std::string& l : t.labels) out += "\t" + l;
  out += "\n";
  char buf[40];
  for (size_t r = 0; r < t.times.size(); ++r) {
    std::snprintf(buf, sizeof buf, "%.17g", t.times[r]);
    out += buf;
    for (Eigen::Index c = 0; c < t.values.cols(); ++c) {
      std::snprintf(buf, sizeof buf, "\t%.17g", t.values(static_cast<Eigen::Index>(r), c));
      out += buf;
    }
    out += "\n";
  }
  return out;
}

}  // namespace animkit
