#include "animkit/io/asf.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "animkit/core/error.h"
#include "animkit/core/file_io.h"
#include "animkit/core/limits.h"
#include "animkit/core/text.h"

namespace animkit {
namespace {

// Animation data is kept in float: a number beyond float's range would become infinite.
constexpr double kMaxValue = 3.4028234663852886e38;


// Splits a line into tokens at `space` characters; '#' starts a comment to the end of the line.
template <class IsSpace>
void split(std::string_view line, std::vector<std::string_view>& out, IsSpace space) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && space(line[i])) ++i;
    if (i >= line.size() || line[i] == '#') return;
    const size_t b = i;
    while (i < line.size() && !space(line[i]) && line[i] != '#') ++i;
    out.push_back(line.substr(b, i - b));
  }
}
// The Acclaim definition: "commas and () parenthesis are used as whitespace".
bool asf_space(char c) { return c == ' ' || c == '\t' || c == '(' || c == ')' || c == ',' || c == '\f' || c == '\v'; }
bool amc_space(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A finite number within float's range, or false.
bool parse_value(std::string_view t, double* v) {
  const char* b = t.data();
  const char* e = b + t.size();
  if (b < e && *b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, *v);
  return b < e && ec == std::errc() && p == e && std::isfinite(*v) && std::abs(*v) <= kMaxValue;
}

bool dof_from(std::string_view t, AsfDof* d) {
  static constexpr std::pair<const char*, AsfDof> table[] = {{"rx", AsfDof::Rx}, {"ry", AsfDof::Ry}, {"rz", AsfDof::Rz},
                                                             {"tx", AsfDof::Tx}, {"ty", AsfDof::Ty}, {"tz", AsfDof::Tz},
                                                             {"l", AsfDof::L}};
  if (t.size() > 2) return false;
  const std::string low = lower(t);
  for (const auto& [name, dof] : table)
    if (low == name) {
      *d = dof;
      return true;
    }
  return false;
}

bool is_rotation(AsfDof d) { return d <= AsfDof::Rz; }
bool is_translation(AsfDof d) { return d >= AsfDof::Tx && d <= AsfDof::Tz; }

std::string dof_list(const std::vector<AsfDof>& dof) {
  std::string s;
  for (AsfDof d : dof) s.append(s.empty() ? "" : " ").append(to_string(d));
  return s.empty() ? "none" : s;
}

// "XYZ" (any case, three distinct axes) → axis indices, the first applied first.
bool axis_order_from(std::string_view t, std::array<int, 3>* order) {
  if (t.size() != 3) return false;
  int seen = 0;
  for (int k = 0; k < 3; ++k) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(t[k])));
    if (c < 'X' || c > 'Z' || (seen & (1 << (c - 'X')))) return false;
    seen |= 1 << (c - 'X');
    (*order)[k] = c - 'X';
  }
  return true;
}

// Rotations about the given axes (0 X, 1 Y, 2 Z), radians, the first applied first:
// R = R_last · … · R_first.
Eigen::Quaterniond ordered_rotation(const std::array<int, 3>& axes, const Eigen::Vector3d& angles) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k = 0; k < 3; ++k) q = Eigen::Quaterniond(Eigen::AngleAxisd(angles[k], Eigen::Vector3d::Unit(axes[k]))) * q;
  return q;
}

class AsfParser {
 public:
  AsfParser(const char* text, size_t size, const std::string& name) : lines_(text, size), legacy_(name) {
    asf_.file = name;
  }
  AsfData run();

 private:
  enum class Section { Start, Header, Skip, Units, Root, Bonedata, Hierarchy };

  [[noreturn]] void fail(const std::string& what) const { fail_at(lines_.number(), what); }
  [[noreturn]] void fail_at(int line, const std::string& what) const {
    throw InputError(asf_.file, "line " + std::to_string(line), what);
  }
  bool next_line() {
    std::string_view line;
    if (!lines_.next(&line)) return false;
    split(line, tok_, asf_space);
    return true;
  }
  double number(std::string_view t, const std::string& what) const {
    double v = 0;
    if (!parse_value(t, &v)) fail(quoted_token(t) + " is not a finite number within single precision (" + what + ")");
    return v;
  }
  // Exactly `n` numbers after the keyword on this line.
  void numbers(double* out, size_t n, const std::string& what) const {
    if (tok_.size() != n + 1)
      fail(what + " takes " + std::to_string(n) + " number" + (n > 1 ? "s" : "") + ", the line has " +
           std::to_string(tok_.size() - 1));
    for (size_t k = 0; k < n; ++k) out[k] = number(tok_[k + 1], what);
  }
  std::string bone_name(std::string_view t) const { return utf8_from_legacy(t); }
  int lookup(std::string_view t) const {
    const auto it = index_.find(bone_name(t));
    return it == index_.end() ? -1 : it->second;
  }
  [[noreturn]] void unknown_bone(std::string_view t, const std::string& where) const {
    std::vector<std::string> names;
    for (const AsfBone& b : asf_.bones) names.push_back(b.name);
    fail(unknown_name_message("bone", bone_name(t.substr(0, 200)), names) + " " + where);
  }

  void keyword();
  void units_line();
  void root_line();
  void bonedata_line();
  void bone_keyword(const std::string& key);
  void read_limits();
  void end_bone();
  void hierarchy_line();
  void finish();

  TextLines lines_;
  LegacyTextReport legacy_;
  AsfData asf_;
  std::vector<std::string_view> tok_;
  Section section_ = Section::Start;
  std::unordered_map<std::string, int> section_lines_;  // keyword → its line: each section once
  std::unordered_map<std::string, int> index_;          // bone name → index
  // The bone between "begin" and "end", and which of its fields were given.
  bool in_bone_ = false;
  AsfBone bone_;
  std::vector<std::string> bone_fields_;
  // :hierarchy: "begin" seen, "end" seen; for each bone, whether it has a parent, and where.
  bool hierarchy_begun_ = false, hierarchy_ended_ = false;
  std::vector<int> parent_line_;  // 0: no parent yet
  int reversed_limits_ = 0, first_reversed_line_ = 0;
  int unknown_sections_ = 0;
};

void AsfParser::keyword() {
  const std::string key = lower(tok_[0]);
  const int line = lines_.number();
  if (in_bone_) fail_at(bone_.line, "the bone begun here has no \"end\" (" + quoted_token(tok_[0]) + " follows)");
  if (section_ == Section::Hierarchy && hierarchy_begun_ && !hierarchy_ended_)
    fail(":hierarchy has no \"end\" before " + quoted_token(tok_[0]));
  static const char* const known[] = {":version", ":name",     ":units",    ":documentation",
                                      ":root",    ":bonedata", ":hierarchy"};
  if (std::find(std::begin(known), std::end(known), key) == std::end(known)) {
    if (unknown_sections_++ == 0)  // once: a crafted file may hold a hundred thousand
      warn(asf_.file + ": line " + std::to_string(line) + ": unknown section " + quoted_token(tok_[0]) + " skipped");
    section_ = Section::Skip;
    return;
  }
  if (const auto [it, fresh] = section_lines_.emplace(key, line); !fresh && key != ":documentation")
    fail("a second " + key + " (the first is at line " + std::to_string(it->second) + ")");
  if (key == ":version" || key == ":name") {
    std::string rest;
    for (size_t k = 1; k < tok_.size(); ++k) rest.append(k > 1 ? " " : "").append(tok_[k]);
    (key == ":version" ? asf_.version : asf_.name) = legacy_(rest, "line " + std::to_string(line));
    section_ = Section::Header;
    return;
  }
  if (key == ":documentation") {  // free text up to the next line that starts with a keyword
    section_ = Section::Skip;
    return;
  }
  if (tok_.size() > 1) fail(quoted_token(tok_[1]) + " after " + key + " (its entries go on the lines below)");
  section_ = key == ":units"      ? Section::Units
             : key == ":root"     ? Section::Root
             : key == ":bonedata" ? Section::Bonedata
                                  : Section::Hierarchy;
}

void AsfParser::units_line() {
  const std::string key = lower(tok_[0]);
  if (key == "angle") {
    const std::string v = tok_.size() == 2 ? lower(tok_[1]) : "";
    if (v == "deg" || v == "degree" || v == "degrees")
      asf_.degrees = true;
    else if (v == "rad" || v == "radian" || v == "radians")
      asf_.degrees = false;
    else
      fail("angle takes deg or rad" + (tok_.size() > 1 ? ", not " + quoted_token(tok_[1]) : std::string()));
  } else if (key == "length") {
    numbers(&asf_.length, 1, "length");
    if (!(asf_.length > 0)) fail("the length unit must be positive (a file unit is 1/length inch)");
  } else if (key == "mass") {
    numbers(&asf_.mass, 1, "mass");
  } else {
    fail("unknown unit " + quoted_token(tok_[0]) + " in :units (ASF has mass, length and angle)");
  }
}

void AsfParser::root_line() {
  const std::string key = lower(tok_[0]);
  AsfRoot& r = asf_.root;
  if (key == "order") {
    r.order.clear();
    for (size_t k = 1; k < tok_.size(); ++k) {
      AsfDof d;
      if (!dof_from(tok_[k], &d) || d == AsfDof::L)
        fail("unknown root channel " + quoted_token(tok_[k]) + " (order lists TX TY TZ RX RY RZ)");
      if (std::find(r.order.begin(), r.order.end(), d) != r.order.end())
        fail("root channel " + quoted_token(tok_[k]) + " listed twice in order");
      r.order.push_back(d);
    }
  } else if (key == "axis") {
    if (tok_.size() != 2 || !axis_order_from(tok_[1], &r.axis_order))
      fail("the root's axis is a rotation order such as XYZ");
  } else if (key == "position") {
    numbers(r.position.data(), 3, "root position");
  } else if (key == "orientation") {
    numbers(r.orientation.data(), 3, "root orientation");
  } else {
    fail("unknown keyword " + quoted_token(tok_[0]) + " in :root (it has order, axis, position and orientation)");
  }
}

void AsfParser::bonedata_line() {
  const std::string key = lower(tok_[0]);
  if (!in_bone_) {
    if (key != "begin") fail("expected \"begin\" of a bone in :bonedata, found " + quoted_token(tok_[0]));
    if (tok_.size() > 1) fail(quoted_token(tok_[1]) + " after begin");
    in_bone_ = true;
    bone_ = AsfBone();
    bone_.line = lines_.number();
    bone_fields_.clear();
    return;
  }
  if (key == "begin") fail_at(bone_.line, "the bone begun here has no \"end\" (another \"begin\" follows)");
  if (key == "end") {
    if (tok_.size() > 1) fail(quoted_token(tok_[1]) + " after end");
    return end_bone();
  }
  if (std::find(bone_fields_.begin(), bone_fields_.end(), key) != bone_fields_.end())
    fail(key + " given twice in the bone begun at line " + std::to_string(bone_.line));
  bone_keyword(key);
  bone_fields_.push_back(key);
}

void AsfParser::bone_keyword(const std::string& key) {
  const std::string of =
      bone_.name.empty() ? "the bone begun at line " + std::to_string(bone_.line) : "bone \"" + bone_.name + "\"";
  if (key == "name") {
    if (tok_.size() != 2) fail("a bone's name is one word");
    bone_.name = legacy_(tok_[1], "line " + std::to_string(lines_.number()));
    if (lower(bone_.name) == "root") fail("a bone cannot be named \"root\" (the AMC's name for the root)");
    if (const auto it = index_.find(bone_.name); it != index_.end())
      fail("a second bone named \"" + bone_.name + "\" (the first begins at line " +
           std::to_string(asf_.bones[it->second].line) + ")");
  } else if (key == "id") {
    int id = 0;
    const std::string_view t = tok_.size() == 2 ? tok_[1] : std::string_view();
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), id);
    if (t.empty() || ec != std::errc() || p != t.data() + t.size()) fail("id takes one integer (" + of + ")");
    bone_.id = id;
  } else if (key == "direction") {
    numbers(bone_.direction.data(), 3, "direction of " + of);
    bone_.direction = bone_.direction.stableNormalized();  // a unit vector by the definition
  } else if (key == "length") {
    numbers(&bone_.length, 1, "length of " + of);
    if (bone_.length < 0) fail("the length of " + of + " is negative");
  } else if (key == "axis") {
    if (tok_.size() != 4 && tok_.size() != 5) fail("axis takes three angles and a rotation order such as XYZ");
    for (int k = 0; k < 3; ++k) bone_.axis[k] = number(tok_[k + 1], "axis of " + of);
    if (tok_.size() == 5 && !axis_order_from(tok_[4], &bone_.axis_order))
      fail(quoted_token(tok_[4]) + " is not a rotation order such as XYZ (axis of " + of + ")");
  } else if (key == "dof") {
    for (size_t k = 1; k < tok_.size(); ++k) {
      AsfDof d;
      if (!dof_from(tok_[k], &d)) fail("unknown dof " + quoted_token(tok_[k]) + " (" + of + "; rx ry rz tx ty tz l)");
      if (std::find(bone_.dof.begin(), bone_.dof.end(), d) != bone_.dof.end())
        fail("dof " + std::string(to_string(d)) + " listed twice (" + of + ")");
      bone_.dof.push_back(d);
    }
  } else if (key == "limits") {
    if (std::find(bone_fields_.begin(), bone_fields_.end(), "dof") == bone_fields_.end())
      fail("limits before dof (" + of + "): each limit belongs to a dof");
    read_limits();
  } else if (key == "bodymass" || key == "cofmass") {
    double v;
    numbers(&v, 1, key + " of " + of);  // physical properties animkit does not use
  } else {
    fail("unknown keyword " + quoted_token(tok_[0]) + " in " + of +
         " (a bone has id, name, direction, length, axis, dof, limits, bodymass, cofmass)");
  }
}

// One (min max) pair per dof, possibly over several lines; -inf and inf mean unbounded.
void AsfParser::read_limits() {
  const size_t want = 2 * bone_.dof.size();
  const std::string of = "limits of " + (bone_.name.empty() ? "the bone begun at line " + std::to_string(bone_.line)
                                                            : "bone \"" + bone_.name + "\"");
  auto limit = [&](std::string_view t, double* v) {
    const std::string low = lower(t.substr(0, 10));
    if (low == "inf" || low == "+inf" || low == "infinity" || low == "+infinity") {
      *v = std::numeric_limits<double>::infinity();
      return true;
    }
    if (low == "-inf" || low == "-infinity") {
      *v = -std::numeric_limits<double>::infinity();
      return true;
    }
    return parse_value(t, v);
  };
  std::vector<double> values;
  size_t k = 1;
  while (values.size() < want) {
    if (k >= tok_.size()) {
      if (!next_line())
        fail(of + ": the file ends after " + std::to_string(values.size() / 2) + " of " + std::to_string(want / 2) +
             " (min max) pairs");
      k = 0;
      double v;
      if (!tok_.empty() && !limit(tok_[0], &v))
        fail(of + ": " + std::to_string(want / 2) + " (min max) pairs, one per dof (" + dof_list(bone_.dof) +
             "), but only " + std::to_string(values.size() / 2) + " before " + quoted_token(tok_[0]));
      continue;
    }
    double v;
    if (!limit(tok_[k], &v)) fail(quoted_token(tok_[k]) + " is not a number, -inf or inf (" + of + ")");
    values.push_back(v);
    ++k;
  }
  if (k < tok_.size())
    fail(of + ": more than " + std::to_string(want / 2) + " (min max) pairs, one per dof (" + dof_list(bone_.dof) +
         ")");
  for (size_t i = 0; i < want; i += 2) {
    bone_.limits.emplace_back(values[i], values[i + 1]);
    if (values[i] > values[i + 1] && reversed_limits_++ == 0) first_reversed_line_ = lines_.number();
  }
}

void AsfParser::end_bone() {
  in_bone_ = false;
  auto has = [&](const char* f) {
    return std::find(bone_fields_.begin(), bone_fields_.end(), f) != bone_fields_.end();
  };
  if (!has("name")) fail_at(bone_.line, "the bone begun here has no name");
  for (const char* f : {"direction", "length"})
    if (!has(f)) fail_at(bone_.line, "bone \"" + bone_.name + "\" has no " + f);
  index_.emplace(bone_.name, static_cast<int>(asf_.bones.size()));
  asf_.bones.push_back(std::move(bone_));
  parent_line_.push_back(0);
}

// "parent child child …", between "begin" and "end".
void AsfParser::hierarchy_line() {
  const int line = lines_.number();
  const std::string key = lower(tok_[0]);
  if (hierarchy_ended_) fail(quoted_token(tok_[0]) + " after the end of :hierarchy");
  if (!hierarchy_begun_) {
    if (key != "begin" || tok_.size() > 1) fail("expected \"begin\" after :hierarchy, found " + quoted_token(tok_[0]));
    hierarchy_begun_ = true;
    return;
  }
  if (key == "end" && tok_.size() == 1) {
    hierarchy_ended_ = true;
    return;
  }
  if (key == "begin") fail("a second \"begin\" in :hierarchy");
  int parent = -1;
  if (key != "root" && (parent = lookup(tok_[0])) < 0) unknown_bone(tok_[0], "in :hierarchy (not in :bonedata)");
  for (size_t k = 1; k < tok_.size(); ++k) {
    if (lower(tok_[k].substr(0, 5)) == "root" && tok_[k].size() == 4)
      fail("the root cannot be a child (of " + quoted_token(tok_[0]) + ")");
    const int child = lookup(tok_[k]);
    if (child < 0) unknown_bone(tok_[k], "in :hierarchy (not in :bonedata)");
    AsfBone& c = asf_.bones[child];
    if (child == parent) fail("bone \"" + c.name + "\" is its own parent");
    if (parent_line_[child])
      fail("bone \"" + c.name + "\" has two parents: \"" + (c.parent < 0 ? "root" : asf_.bones[c.parent].name) +
           "\" (line " + std::to_string(parent_line_[child]) + ") and " + quoted_token(tok_[0]));
    parent_line_[child] = line;
    c.parent = parent;
    (parent < 0 ? asf_.root_children : asf_.bones[parent].children).push_back(child);
  }
}

// Every bone hangs from the root, without cycles, within animkit's depth.
void AsfParser::finish() {
  const int n = static_cast<int>(asf_.bones.size());
  for (int b = 0; b < n; ++b)
    if (!parent_line_[b])
      fail_at(asf_.bones[b].line, "bone \"" + asf_.bones[b].name + "\" is not attached by :hierarchy");
  // Depth-first from the root, iteratively (a crafted chain may be a million bones long).
  std::vector<int> depth(n, 0);
  std::vector<int> stack(asf_.root_children.rbegin(), asf_.root_children.rend());
  for (int b : stack) depth[b] = 2;  // the root is level 1
  int reached = 0;
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    ++reached;
    const AsfBone& bone = asf_.bones[b];
    // A bone without children gets an end node, one level further.
    if (depth[b] + (bone.children.empty() ? 1 : 0) > limits::kMaxHierarchyDepth)
      fail_at(parent_line_[b], "bones nest deeper than " + std::to_string(limits::kMaxHierarchyDepth) +
                                   " levels with their end nodes (animkit's limit), at \"" + bone.name + "\"");
    for (auto c = bone.children.rbegin(); c != bone.children.rend(); ++c) {
      depth[*c] = depth[b] + 1;
      stack.push_back(*c);
    }
  }
  if (reached < n) {
    // Each bone has one parent, so a bone the root does not reach sits on or below a cycle:
    // walk up from it until a bone repeats.
    int b = 0;
    while (depth[b]) ++b;
    std::vector<char> on_path(n, 0);
    while (!on_path[b]) {
      on_path[b] = 1;
      b = asf_.bones[b].parent;
    }
    std::string cycle = "\"" + asf_.bones[b].name + "\"";
    int count = 0;
    for (int c = asf_.bones[b].parent; c != b && count < 8; c = asf_.bones[c].parent, ++count)
      cycle = "\"" + asf_.bones[c].name + "\" → " + cycle;
    fail_at(parent_line_[b], "bones " + (count == 8 ? "... → " : "\"" + asf_.bones[b].name + "\" → ") + cycle +
                                 " form a cycle in :hierarchy (they never reach the root)");
  }
  if (reversed_limits_)
    warn(asf_.file + ": line " + std::to_string(first_reversed_line_) + ": " + std::to_string(reversed_limits_) +
         " limit(s) with min above max (kept as written)");
}

AsfData AsfParser::run() {
  while (next_line()) {
    if (tok_.empty()) continue;
    if (tok_[0].front() == ':') {
      keyword();
      continue;
    }
    switch (section_) {
      case Section::Start: fail("not an ASF file (expected a keyword such as :version, found " + quoted_token(tok_[0]) + ")");
      case Section::Header: fail(quoted_token(tok_[0]) + " outside a section");
      case Section::Skip: break;
      case Section::Units: units_line(); break;
      case Section::Root: root_line(); break;
      case Section::Bonedata: bonedata_line(); break;
      case Section::Hierarchy: hierarchy_line(); break;
    }
  }
  if (in_bone_) fail_at(bone_.line, "the bone begun here has no \"end\" (the file ends)");
  if (section_lines_.empty()) fail_at(1, "not an ASF file (no :version, :root, :bonedata or :hierarchy)");
  if (hierarchy_begun_ && !hierarchy_ended_) fail(":hierarchy has no \"end\" (the file ends)");
  finish();
  return std::move(asf_);
}

}  // namespace

const char* to_string(AsfDof d) {
  switch (d) {
    case AsfDof::Rx: return "rx";
    case AsfDof::Ry: return "ry";
    case AsfDof::Rz: return "rz";
    case AsfDof::Tx: return "tx";
    case AsfDof::Ty: return "ty";
    case AsfDof::Tz: return "tz";
    case AsfDof::L: return "l";
  }
  return "?";
}

int AsfData::find(std::string_view bone) const {
  for (size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == bone) return static_cast<int>(i);
  return -1;
}

int AsfData::dof_count() const {
  int n = static_cast<int>(root.order.size());
  for (const AsfBone& b : bones) n += static_cast<int>(b.dof.size());
  return n;
}

AsfData parse_asf(const char* text, size_t size, const std::string& name) { return AsfParser(text, size, name).run(); }

AsfData load_asf(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_asf(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

// ---- AMC ----------------------------------------------------------------------------------

AmcData parse_amc(const char* text, size_t size, const AsfData& asf, const std::string& name) {
  AmcData amc;
  amc.file = name;
  amc.degrees = asf.degrees;
  const int nb = static_cast<int>(asf.bones.size());
  int column = static_cast<int>(asf.root.order.size());
  for (const AsfBone& b : asf.bones) {
    amc.bone_column.push_back(column);
    column += static_cast<int>(b.dof.size());
  }
  amc.channel_count = column;
  std::unordered_map<std::string_view, int> index;
  for (int b = 0; b < nb; ++b) index.emplace(asf.bones[b].name, b);
  index.emplace("root", nb);

  TextLines lines(text, size);
  auto fail = [&](const std::string& what) -> void {
    throw InputError(name, "line " + std::to_string(lines.number()), what);
  };
  // Values held from the previous frame make a frame cost no bytes: the total is bounded by
  // the file's size all the same (a written value takes two bytes at least, CMU's thirteen).
  const double max_values = static_cast<double>(size) + amc.channel_count;
  std::vector<int> seen(nb + 1, -1);  // the last frame that listed each bone (the root last)
  std::vector<std::string_view> tok;
  std::string_view line;
  bool warned_keyword = false;
  int frame = -1, number = 0;
  auto dof_of = [&](int b) -> const std::vector<AsfDof>& { return b == nb ? asf.root.order : asf.bones[b].dof; };
  auto name_of = [&](int b) -> const std::string& {
    static const std::string root = "root";
    return b == nb ? root : asf.bones[b].name;
  };
  auto check_frame = [&]() {
    if (!amc.fully_specified || frame < 0) return;
    for (int b = 0; b <= nb; ++b)
      if (!dof_of(b).empty() && seen[b] != frame)
        throw InputError(name, "line " + std::to_string(amc.lines[frame]),
                         "frame " + std::to_string(number) + " has no line for bone \"" + name_of(b) +
                             "\" (the file is :FULLY-SPECIFIED)");
  };
  while (lines.next(&line)) {
    split(line, tok, amc_space);
    if (tok.empty()) continue;
    const std::string_view t0 = tok[0];
    if (t0.front() == ':') {
      if (frame >= 0) fail(quoted_token(t0) + " after the first frame (keywords go before the frames)");
      std::string key(t0);
      for (char& c : key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      if (key == ":FULLY-SPECIFIED")
        amc.fully_specified = true;
      else if (key == ":DEGREES")
        amc.degrees = true;
      else if (key == ":RADIANS")
        amc.degrees = false;
      else if (!warned_keyword) {
        warned_keyword = true;
        warn(name + ": line " + std::to_string(lines.number()) + ": unknown keyword " + quoted_token(t0) + " ignored");
      }
      continue;
    }
    if (tok.size() == 1 && std::all_of(t0.begin(), t0.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      int n = 0;
      auto [p, ec] = std::from_chars(t0.data(), t0.data() + t0.size(), n);
      if (ec != std::errc() || p != t0.data() + t0.size()) fail("frame number " + quoted_token(t0) + " is too large");
      check_frame();
      if (frame < 0)
        amc.first_frame = n;
      else if (static_cast<long long>(n) != static_cast<long long>(number) + 1)
        fail("frame numbers count up by one: frame " + std::to_string(n) + " follows frame " + std::to_string(number));
      if ((frame + 2.0) * amc.channel_count > max_values)
        fail("frame " + std::to_string(n) +
             " would hold more values than one per byte of the file (the bones it leaves out keep their values)");
      // A new row: the previous frame's values (kept where this frame names no bone), or zeros.
      const size_t cc = static_cast<size_t>(amc.channel_count);
      const size_t old = amc.values.size();
      amc.values.resize(old + cc, 0.0);
      if (frame >= 0) std::copy_n(amc.values.begin() + (old - cc), cc, amc.values.begin() + old);
      amc.lines.push_back(lines.number());
      ++frame;
      number = n;
      continue;
    }
    if (frame < 0)
      fail(quoted_token(t0) + " before the first frame number (each frame starts with a line holding its number)");
    auto it = index.find(t0.size() == 4 && lower(t0) == "root" ? std::string_view("root") : t0);
    if (it == index.end() && !is_valid_utf8(t0)) it = index.find(utf8_from_legacy(t0));  // as the ASF's names were
    if (it == index.end()) {
      std::vector<std::string> names;
      for (const AsfBone& b : asf.bones) names.push_back(b.name);
      fail(unknown_name_message("bone", utf8_from_legacy(t0.substr(0, 200)), names) + " in the skeleton " + asf.file);
    }
    const int b = it->second;
    const std::vector<AsfDof>& dof = dof_of(b);
    if (tok.size() - 1 != dof.size())
      fail("bone \"" + name_of(b) + "\" has " + std::to_string(dof.size()) + " degree(s) of freedom (" +
           (b == nb ? "order " : "dof ") + dof_list(dof) + "), the line has " + std::to_string(tok.size() - 1) +
           " value(s)");
    if (seen[b] == frame) fail("bone \"" + name_of(b) + "\" appears twice in frame " + std::to_string(number));
    seen[b] = frame;
    double* row = amc.values.data() + static_cast<size_t>(frame) * amc.channel_count;
    const int first = b == nb ? 0 : amc.bone_column[b];
    for (size_t k = 0; k < dof.size(); ++k)
      if (!parse_value(tok[k + 1], &row[first + k]))
        fail(quoted_token(tok[k + 1]) + " is not a finite number within single precision (bone \"" + name_of(b) +
             "\", frame " + std::to_string(number) + ")");
  }
  if (frame < 0) throw InputError(name, "", "holds no frames (each frame starts with a line holding its number)");
  check_frame();
  return amc;
}

AmcData load_amc(const std::string& path, const AsfData& asf) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_amc(reinterpret_cast<const char*>(bytes.data()), bytes.size(), asf, path);
}

std::vector<std::string> asf_candidates_for_amc(const std::string& amc_path) {
  const std::filesystem::path p(amc_path);
  const std::string stem = p.stem().string();
  std::vector<std::string> out;
  if (const size_t u = stem.rfind('_'); u != std::string::npos && u > 0)
    out.push_back((p.parent_path() / (stem.substr(0, u) + ".asf")).string());
  out.push_back((p.parent_path() / (stem + ".asf")).string());
  return out;
}

std::string find_asf_for_amc(const std::string& amc_path, const std::string& asf) {
  if (!asf.empty()) return asf;
  const std::vector<std::string> tried = asf_candidates_for_amc(amc_path);
  for (const std::string& c : tried) {
    std::error_code ec;
    if (std::filesystem::exists(c, ec)) return c;
  }
  std::string list;
  for (const std::string& c : tried) list.append(list.empty() ? "" : " or ").append(c);
  throw InputError(
      amc_path, "",
      "no skeleton for this AMC: " + list + " (CMU's naming) does not exist; name the ASF with --asf FILE");
}

// ---- ASF/AMC → Scene ----------------------------------------------------------------------

namespace {

// The pieces of one frame's motion, from the AMC's columns.
struct Motion {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< M, about the local axes
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         ///< tx ty tz
  double length = 0;                                             ///< l
};

Motion motion_of(const std::vector<AsfDof>& dof, const double* v, double angle_scale) {
  Motion m;
  for (size_t k = 0; k < dof.size(); ++k) {
    const AsfDof d = dof[k];
    if (is_rotation(d))
      m.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(v[k] * angle_scale,
                                                        Eigen::Vector3d::Unit(static_cast<int>(d)))) *
                   m.rotation;  // the first listed applied first
    else if (is_translation(d))
      m.translation[static_cast<int>(d) - static_cast<int>(AsfDof::Tx)] = v[k];
    else
      m.length = v[k];
  }
  return m;
}

// A rotation and translation track on one joint, filled frame by frame.
struct Tracks {
  Track rotation, translation;
  Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
  void add_rotation(Eigen::Quaterniond q, int f) {
    q.normalize();
    if (f > 0 && q.coeffs().dot(previous.coeffs()) < 0) q.coeffs() = -q.coeffs();  // one hemisphere: clean slerp
    previous = q;
    rotation.values.insert(rotation.values.end(), {float(q.x()), float(q.y()), float(q.z()), float(q.w())});
  }
};

}  // namespace

Scene asf_to_scene(const AsfData& asf, const AmcData* amc, const AcclaimSceneOptions& options) {
  Scene s;
  s.format = amc ? "Acclaim ASF/AMC" : "Acclaim ASF";
  s.source = amc ? amc->file : asf.file;
  const int nb = static_cast<int>(asf.bones.size());
  const double asf_angle = asf.degrees ? std::numbers::pi / 180 : 1.0;
  auto fits_float = [](const Eigen::Vector3d& v) { return v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxValue; };
  auto vector_of = [&](int b, double extra_length) -> Eigen::Vector3d {  // start → end of bone b
    return asf.bones[b].direction * (asf.bones[b].length + extra_length);
  };

  // Nodes: the root, then the bones depth-first (children in :hierarchy order), each leaf's
  // end node right after it. Iterative: parse_asf bounds the depth, not the length of a chain.
  std::vector<int> node_of_bone(nb, -1), end_of_bone(nb, -1);
  {
    Node root;
    root.name = "root";
    if (!fits_float(asf.root.position)) throw InputError(asf.file, ":root", "position beyond single precision");
    root.local.translation = asf.root.position.cast<float>();
    root.local.rotation = ordered_rotation(asf.root.axis_order, asf.root.orientation * asf_angle).cast<float>();
    s.nodes.push_back(root);
  }
  std::vector<std::pair<int, int>> stack;  // bone, parent node
  for (auto c = asf.root_children.rbegin(); c != asf.root_children.rend(); ++c) stack.emplace_back(*c, 0);
  while (!stack.empty()) {
    const auto [b, parent] = stack.back();
    stack.pop_back();
    if (b < 0 || b >= nb || node_of_bone[b] >= 0)
      throw InputError(asf.file, ":hierarchy", "a bone is reached twice or is out of range (not a tree)");
    const AsfBone& bone = asf.bones[b];
    Node node;
    node.name = bone.name;
    node.parent = parent;
    if (bone.parent >= 0) node.local.translation = vector_of(bone.parent, 0).cast<float>();
    node_of_bone[b] = static_cast<int>(s.nodes.size());
    s.nodes.push_back(node);
    if (bone.children.empty()) {
      Node end;
      end.name = bone.name + "_end";
      end.parent = node_of_bone[b];
      end.local.translation = vector_of(b, 0).cast<float>();
      end_of_bone[b] = static_cast<int>(s.nodes.size());
      s.nodes.push_back(end);
    }
    for (auto c = bone.children.rbegin(); c != bone.children.rend(); ++c) stack.emplace_back(*c, node_of_bone[b]);
  }
  for (int b = 0; b < nb; ++b)
    if (node_of_bone[b] < 0)
      throw InputError(asf.file, ":hierarchy", "bone \"" + asf.bones[b].name + "\" is not reached from the root");
  s.build_skeleton();
  if (!amc) return s;

  // ---- the clip: one key per AMC frame.
  if (amc->channel_count != asf.dof_count() || amc->bone_column.size() != asf.bones.size())
    throw InputError(amc->file, "", "was read against another skeleton than " + asf.file);
  if (!(options.fps > 0 && options.fps <= 1e6))
    throw InputError(amc->file, "frame rate", "must be positive and at most 1e6 frames per second");
  const int nf = amc->frame_count();
  const size_t cc = static_cast<size_t>(amc->channel_count);
  const double amc_angle = amc->degrees ? std::numbers::pi / 180 : 1.0;
  std::vector<float> times(nf);
  for (int f = 0; f < nf; ++f) {
    times[f] = static_cast<float>(f / options.fps);
    if (f > 0 && !(times[f] > times[f - 1]))
      throw InputError(amc->file, "frame rate",
                       std::to_string(nf) + " frames at " + std::to_string(options.fps) +
                           " frames/s pass single precision's resolution of time");
  }
  auto value_error = [&](int f, const std::string& node) {
    throw InputError(amc->file, "line " + std::to_string(amc->lines[f]),
                     "the translation of \"" + node + "\" in frame " + std::to_string(amc->first_frame + f) +
                         " is beyond single precision");
  };
  Clip clip;
  clip.name = options.clip_name.empty() ? std::filesystem::path(amc->file).stem().string() : options.clip_name;
  clip.sample_period = 1.0 / options.fps;
  auto start = [&](Tracks& t, int node, bool rotation, bool translation) {
    t.rotation.target = t.translation.target = s.joint_of_node[node];
    t.rotation.path = TrackPath::Rotation;
    t.rotation.width = 4;
    t.translation.path = TrackPath::Translation;
    t.translation.width = 3;
    if (rotation) {
      t.rotation.times = times;
      t.rotation.values.reserve(4 * size_t(nf));
    }
    if (translation) {
      t.translation.times = times;
      t.translation.values.reserve(3 * size_t(nf));
    }
  };
  auto finish = [&](Tracks& t) {
    if (!t.translation.times.empty()) clip.tracks.push_back(std::move(t.translation));
    if (!t.rotation.times.empty()) clip.tracks.push_back(std::move(t.rotation));
  };
  auto push3 = [](Track& t, const Eigen::Vector3d& v) {
    t.values.insert(t.values.end(), {float(v.x()), float(v.y()), float(v.z())});
  };

  // The root: position + (TX, TY, TZ); R(orientation) · R(RX, RY, RZ in order).
  {
    const std::vector<AsfDof>& order = asf.root.order;
    const bool moves = std::any_of(order.begin(), order.end(), is_translation);
    const bool turns = std::any_of(order.begin(), order.end(), is_rotation);
    const Eigen::Quaterniond preset = ordered_rotation(asf.root.axis_order, asf.root.orientation * asf_angle);
    Tracks t;
    start(t, 0, turns, moves);
    for (int f = 0; f < nf && (moves || turns); ++f) {
      const Motion m = motion_of(order, &amc->values[f * cc], amc_angle);
      if (moves) {
        const Eigen::Vector3d p = asf.root.position + m.translation;
        if (!fits_float(p)) value_error(f, "root");
        push3(t.translation, p);
      }
      if (turns) t.add_rotation(preset * m.rotation, f);
    }
    finish(t);
  }
  // The bones: L = C · M · C⁻¹ after the parent; tx ty tz along the local axes; l lengthens.
  auto has = [](const std::vector<AsfDof>& dof, bool (*kind)(AsfDof)) {
    return std::any_of(dof.begin(), dof.end(), kind);
  };
  auto is_length = [](AsfDof d) { return d == AsfDof::L; };
  for (int b = 0; b < nb; ++b) {
    const AsfBone& bone = asf.bones[b];
    const bool turns = has(bone.dof, is_rotation);
    const bool parent_stretches = bone.parent >= 0 && has(asf.bones[bone.parent].dof, is_length);
    const bool moves = has(bone.dof, is_translation) || parent_stretches;
    const bool stretches = has(bone.dof, is_length) && end_of_bone[b] >= 0;
    if (!turns && !moves && !stretches) continue;
    const Eigen::Quaterniond c = ordered_rotation(bone.axis_order, bone.axis * asf_angle);
    const Eigen::Quaterniond c_inv = c.conjugate();
    const double* col = amc->values.data() + amc->bone_column[b];
    const double* parent_col = bone.parent >= 0 ? amc->values.data() + amc->bone_column[bone.parent] : nullptr;
    Tracks t, end;
    start(t, node_of_bone[b], turns, moves);
    if (stretches) start(end, end_of_bone[b], false, true);
    for (int f = 0; f < nf; ++f) {
      const Motion m = motion_of(bone.dof, col + f * cc, amc_angle);
      if (turns) t.add_rotation(c * m.rotation * c_inv, f);
      if (moves) {
        Eigen::Vector3d p = c * m.translation;
        if (bone.parent >= 0)
          p += vector_of(bone.parent,
                         parent_stretches ? motion_of(asf.bones[bone.parent].dof, parent_col + f * cc, 1).length : 0);
        if (!fits_float(p)) value_error(f, bone.name);
        push3(t.translation, p);
      }
      if (stretches) {
        const Eigen::Vector3d e = vector_of(b, m.length);
        if (!fits_float(e)) value_error(f, bone.name + "_end");
        push3(end.translation, e);
      }
    }
    finish(t);
    finish(end);
  }
  s.clips.push_back(std::move(clip));
  return s;
}

Scene load_acclaim_scene(const std::string& path, const std::string& asf_path, double fps) {
  if (file_extension(path) == ".asf") return asf_to_scene(load_asf(path), nullptr);
  const AsfData asf = load_asf(find_asf_for_amc(path, asf_path));
  const AmcData amc = load_amc(path, asf);
  AcclaimSceneOptions o;
  o.fps = fps;
  return asf_to_scene(asf, &amc, o);
}

}  // namespace animkit
