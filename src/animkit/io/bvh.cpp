#include "animkit/io/bvh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numbers>
#include <sstream>
#include <string_view>
#include <charconv>
#include <unordered_set>

#include "animkit/core/error.h"
#include "animkit/core/euler.h"
#include "animkit/core/file_io.h"
#include "animkit/core/limits.h"
#include "animkit/core/text.h"

namespace animkit {
namespace {

// Animation data is kept in float: a number beyond float's range would become infinite.
constexpr double kMaxValue = 3.4028234663852886e38;

// A forward-only tokenizer over the whole text that knows its line number. Tokens are views
// into the text: no per-token allocation.
class Lexer {
 public:
  Lexer(const char* p, size_t n, const std::string& name) : p_(p), end_(p + n), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name_, "line " + std::to_string(line_), what);
  }
  [[noreturn]] void fail_at(int line, const std::string& what) const {
    throw InputError(name_, "line " + std::to_string(line), what);
  }
  int line() const { return line_; }

  void skip_space() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\n')) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
  }
  bool at_end() {
    skip_space();
    return p_ >= end_;
  }

  std::string_view token() {
    skip_space();
    if (p_ >= end_) fail("unexpected end of file");
    const char* b = p_;
    while (p_ < end_ && !(*p_ == ' ' || *p_ == '\t' || *p_ == '\r' || *p_ == '\n')) ++p_;
    return {b, static_cast<size_t>(p_ - b)};
  }
  std::string_view peek() {
    const char* save = p_;
    const int save_line = line_;
    std::string_view t = at_end() ? std::string_view() : token();
    p_ = save;
    line_ = save_line;
    return t;
  }
  void expect(std::string_view want) {
    const std::string_view t = token();
    if (t != want) fail("expected \"" + std::string(want) + "\", found \"" + std::string(t) + "\"");
  }
  // The rest of the current line, trimmed (joint names may contain spaces or colons).
  std::string_view rest_of_line() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t')) ++p_;
    const char* b = p_;
    while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
    const char* e = p_;
    while (e > b && (e[-1] == ' ' || e[-1] == '\t')) --e;
    return {b, static_cast<size_t>(e - b)};
  }
  double number() {
    const std::string_view t = token();
    return parse_number(t);
  }
  double parse_number(std::string_view t) const {
    double v = 0;
    const char* b = t.data();
    if (!t.empty() && *b == '+') ++b;
    auto [ptr, ec] = std::from_chars(b, t.data() + t.size(), v);
    if (ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(v))
      fail("\"" + std::string(t) + "\" is not a finite number");
    if (std::abs(v) > kMaxValue)
      fail("\"" + std::string(t) + "\" is beyond single precision (animkit keeps motion in float)");
    return v;
  }
  const char* pos() const { return p_; }
  const char* end() const { return end_; }
  void set_pos(const char* p, int line) {
    p_ = p;
    line_ = line;
  }

 private:
  const char* p_;
  const char* end_;
  std::string name_;
  int line_ = 1;
};

bool channel_from(std::string_view s, BvhChannel* c) {
  static constexpr std::pair<const char*, BvhChannel> table[] = {
      {"xposition", BvhChannel::Xposition}, {"yposition", BvhChannel::Yposition}, {"zposition", BvhChannel::Zposition},
      {"xrotation", BvhChannel::Xrotation}, {"yrotation", BvhChannel::Yrotation}, {"zrotation", BvhChannel::Zrotation}};
  if (s.size() != 9) return false;
  char low[10] = {0};
  for (size_t i = 0; i < 9; ++i) low[i] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[i])));
  for (auto& [n, ch] : table)
    if (std::strcmp(low, n) == 0) {
      *c = ch;
      return true;
    }
  return false;
}

const char* channel_name(BvhChannel c) {
  switch (c) {
    case BvhChannel::Xposition: return "Xposition";
    case BvhChannel::Yposition: return "Yposition";
    case BvhChannel::Zposition: return "Zposition";
    case BvhChannel::Xrotation: return "Xrotation";
    case BvhChannel::Yrotation: return "Yrotation";
    case BvhChannel::Zrotation: return "Zrotation";
  }
  return "?";
}

struct JointContext {
  std::unordered_set<std::string> names;
  LegacyTextReport legacy;
};

void parse_joint(Lexer& lx, BvhData& bvh, int parent, JointContext& ctx, bool end_site, int depth) {
  if (depth > limits::kMaxHierarchyDepth)
    lx.fail("joints nest deeper than " + std::to_string(limits::kMaxHierarchyDepth) + " levels (animkit's limit)");
  BvhJoint j;
  j.parent = parent;
  j.end_site = end_site;
  const int name_line = lx.line();
  bool brace_on_name_line = false;
  if (end_site) {
    j.name = bvh.joints[parent].name + "_end";
    brace_on_name_line = true;  // the caller consumed "End Site {"
  } else {
    std::string_view nm = lx.rest_of_line();
    if (!nm.empty() && nm.back() == '{') {  // "JOINT name {" on one line
      nm.remove_suffix(1);
      while (!nm.empty() && (nm.back() == ' ' || nm.back() == '\t')) nm.remove_suffix(1);
      brace_on_name_line = true;
    }
    if (nm.empty()) lx.fail("joint without a name");
    j.name = ctx.legacy(nm, "line " + std::to_string(name_line));
    if (!ctx.names.insert(j.name).second) lx.fail_at(name_line, "duplicate joint name \"" + j.name + "\"");
  }
  if (!brace_on_name_line) {
    lx.skip_space();
    const int bl = lx.line();
    const std::string_view t = lx.token();
    if (t != "{") lx.fail_at(bl, "missing \"{\" after joint \"" + j.name + "\" (found \"" + std::string(t) + "\")");
  }
  const int self = static_cast<int>(bvh.joints.size());
  bvh.joints.push_back(j);
  bool have_offset = false;
  while (true) {
    lx.skip_space();
    const int tline = lx.line();
    const std::string_view t = lx.token();
    if (t == "}") break;
    if (t == "OFFSET") {
      for (int k = 0; k < 3; ++k) bvh.joints[self].offset[k] = lx.number();
      have_offset = true;
    } else if (t == "CHANNELS") {
      if (end_site) lx.fail("an End Site has no CHANNELS");
      const double n = lx.number();
      if (n != 3 && n != 6 && !(n >= 1 && n <= 6 && n == std::floor(n)))
        lx.fail("CHANNELS count " + std::to_string(n) + " is not between 1 and 6");
      auto& ch = bvh.joints[self].channels;
      ch.clear();
      bvh.joints[self].first_channel = bvh.channel_count;
      for (int k = 0; k < static_cast<int>(n); ++k) {
        const std::string_view c = lx.token();
        BvhChannel bc;
        if (!channel_from(c, &bc))
          lx.fail("unknown channel \"" + std::string(c) + "\" (CHANNELS says " + std::to_string(static_cast<int>(n)) +
                  ")");
        for (BvhChannel prev : ch)
          if (prev == bc) lx.fail("channel " + std::string(channel_name(bc)) + " listed twice");
        ch.push_back(bc);
      }
      bvh.channel_count += static_cast<int>(n);
    } else if (t == "JOINT") {
      if (end_site) lx.fail("an End Site cannot have children");
      parse_joint(lx, bvh, self, ctx, false, depth + 1);
    } else if (t == "End") {
      if (end_site) lx.fail("an End Site cannot have children");
      lx.expect("Site");
      if (lx.peek() != "{") lx.fail("expected \"{\" after End Site");
      lx.token();
      parse_joint(lx, bvh, self, ctx, true, depth + 1);
    } else if (t == "MOTION" || t == "ROOT") {
      lx.fail_at(tline,
                 "missing \"}\" before " + std::string(t) + " (joint \"" + bvh.joints[self].name + "\" is still open)");
    } else {
      lx.fail_at(tline, "unexpected \"" + std::string(t) + "\" in joint \"" + bvh.joints[self].name + "\"");
    }
  }
  if (!have_offset) lx.fail_at(name_line, "joint \"" + bvh.joints[self].name + "\" has no OFFSET");
}

}  // namespace

BvhData parse_bvh(const char* text, size_t size, const std::string& name) {
  Lexer lx(text, size, name);
  BvhData bvh;
  JointContext ctx{{}, LegacyTextReport(name)};
  if (lx.at_end()) lx.fail("empty file");
  lx.expect("HIERARCHY");
  while (lx.peek() == "ROOT") {
    lx.token();
    parse_joint(lx, bvh, -1, ctx, false, 1);
  }
  if (bvh.joints.empty()) lx.fail("no ROOT joint");
  const std::string_view m = lx.token();
  if (m == "}") lx.fail("unbalanced \"}\" (one more than the joints opened)");
  if (m != "MOTION") lx.fail("expected MOTION, found \"" + std::string(m) + "\"");
  lx.expect("Frames:");
  lx.skip_space();
  const int frames_line = lx.line();
  const double declared = lx.number();
  if (declared < 0 || declared != std::floor(declared))
    lx.fail_at(frames_line, "Frames: " + std::to_string(declared) + " is not a frame count");
  // Beyond 1e9 frames (4.6 h at 60 fps... times 16000) no real take goes; the bound keeps the size_t conversion
  // defined.
  if (declared > 1e9) lx.fail_at(frames_line, "Frames: " + std::to_string(declared) + " is implausibly large");
  lx.expect("Frame");
  lx.expect("Time:");
  bvh.frame_time = lx.number();
  if (!(bvh.frame_time > 0)) lx.fail("Frame Time must be positive");
  // Frame lines: one frame per line, exactly channel_count numbers each.
  const int nc = bvh.channel_count;
  const size_t want = static_cast<size_t>(declared);
  bvh.frames.reserve(std::min<size_t>(want, size / std::max(1, 2 * nc) + 1) * nc);
  // Move to the start of the next line.
  const char* p = lx.pos();
  const char* end = lx.end();
  int line = lx.line();
  while (p < end && *p != '\n') ++p;
  size_t got = 0;
  while (p < end) {
    ++p;  // past '\n'
    ++line;
    const char* b = p;
    while (p < end && *p != '\n') ++p;
    const char* e = p;
    // Blank (or whitespace-only) lines are skipped, wherever they are.
    const char* q = b;
    while (q < e && (*q == ' ' || *q == '\t' || *q == '\r')) ++q;
    if (q == e) continue;
    int count = 0;
    while (q < e) {
      const char* tb = q;
      while (q < e && !(*q == ' ' || *q == '\t' || *q == '\r')) ++q;
      double v;
      const char* nb = (*tb == '+') ? tb + 1 : tb;
      auto [ptr, ec] = std::from_chars(nb, q, v);
      if (ec != std::errc() || ptr != q || !std::isfinite(v))
        lx.fail_at(line, "\"" + std::string(tb, q) + "\" is not a finite number (frame " + std::to_string(got) + ")");
      if (std::abs(v) > kMaxValue)
        lx.fail_at(line,
                   "\"" + std::string(tb, q) + "\" is beyond single precision (frame " + std::to_string(got) + ")");
      if (count < nc) bvh.frames.push_back(v);
      ++count;
      while (q < e && (*q == ' ' || *q == '\t' || *q == '\r')) ++q;
    }
    if (count != nc) {
      const bool last_line = p >= end;
      lx.fail_at(line, "frame " + std::to_string(got) + " has " + std::to_string(count) +
                           " numbers, the hierarchy declares " + std::to_string(nc) + " channels" +
                           (last_line && count < nc ? " (file cut mid-frame?)" : ""));
    }
    ++got;
  }
  if (got < want)
    throw InputError(
        name, "line " + std::to_string(frames_line),
        "Frames: " + std::to_string(want) + " but the file holds " + std::to_string(got) + " frames (truncated?)");
  if (got > want)
    warn(name + ": line " + std::to_string(frames_line) + ": Frames: " + std::to_string(want) + " but " +
         std::to_string(got) + " frame lines follow; reading all " + std::to_string(got));
  return bvh;
}

BvhData load_bvh(const std::string& path) {
  const std::vector<unsigned char> bytes = read_file_bytes(path);
  return parse_bvh(reinterpret_cast<const char*>(bytes.data()), bytes.size(), path);
}

namespace {
// Fixed six decimals, as BVH files are usually written; |v| up to DBL_MAX needs 309 digits
// before the point (found by the fuzzer), so the buffer is sized for the worst case.
void append_number(std::string& out, double v) {
  if (!std::isfinite(v))
    throw InputError("", "BVH output", "a value is not finite (the input's numbers overflow); nothing was written");
  char buf[400];
  const int n = std::snprintf(buf, sizeof buf, "%.6f", v);
  out.append(buf, static_cast<size_t>(std::clamp(n, 0, static_cast<int>(sizeof buf) - 1)));
}
}  // namespace

std::string format_bvh(const BvhData& bvh) {
  std::string out = "HIERARCHY\n";
  const int n = static_cast<int>(bvh.joints.size());
  std::vector<int> depth(n, 0);
  // Emit in file order; close braces when the next joint is not a descendant.
  std::vector<int> open;
  auto indent = [&](int d) { out.append(static_cast<size_t>(d), '\t'); };
  for (int i = 0; i < n; ++i) {
    const BvhJoint& j = bvh.joints[i];
    while (!open.empty() && open.back() != j.parent) {
      open.pop_back();
      indent(static_cast<int>(open.size()));
      out += "}\n";
    }
    const int d = static_cast<int>(open.size());
    indent(d);
    if (j.end_site)
      out += "End Site\n";
    else
      out += (j.parent < 0 ? "ROOT " : "JOINT ") + j.name + "\n";
    indent(d);
    out += "{\n";
    indent(d + 1);
    out += "OFFSET ";
    for (int k = 0; k < 3; ++k) {
      append_number(out, j.offset[k]);
      out += k < 2 ? " " : "\n";
    }
    if (!j.end_site) {
      indent(d + 1);
      out += "CHANNELS " + std::to_string(j.channels.size());
      for (BvhChannel c : j.channels) out += std::string(" ") + channel_name(c);
      out += "\n";
    }
    open.push_back(i);
  }
  while (!open.empty()) {
    open.pop_back();
    indent(static_cast<int>(open.size()));
    out += "}\n";
  }
  out += "MOTION\nFrames: " + std::to_string(bvh.frame_count()) + "\nFrame Time: ";
  // The shortest text that reads back as the same double: the rate round-trips (1/120 s is
  // 0.008333333333333333, not 0.008333, which is 120.005 frames/s).
  if (!std::isfinite(bvh.frame_time))
    throw InputError("", "BVH output", "the frame time is not finite; nothing was written");
  char ft[64];
  const auto res = std::to_chars(ft, ft + sizeof ft, bvh.frame_time);
  out.append(ft, res.ptr);
  out += "\n";
  const int nc = bvh.channel_count;
  for (int f = 0; f < bvh.frame_count(); ++f) {
    for (int c = 0; c < nc; ++c) {
      if (c) out += ' ';
      append_number(out, bvh.frames[static_cast<size_t>(f) * nc + c]);
    }
    out += '\n';
  }
  return out;
}

void save_bvh(const BvhData& bvh, const std::string& path) {
  std::string text;
  try {
    text = format_bvh(bvh);
  } catch (const InputError& e) {
    throw InputError(path, e.where(), e.problem());
  }
  write_file_atomic(path,
                    [&](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

// ---- BVH ↔ Scene --------------------------------------------------------------------------

Scene bvh_to_scene(const BvhData& bvh, const std::string& clip_name) {
  Scene s;
  s.format = "BVH";
  const int n = static_cast<int>(bvh.joints.size());
  for (const BvhJoint& j : bvh.joints) {
    Node node;
    node.name = j.name;
    node.parent = j.parent;
    node.local.translation = j.offset.cast<float>();
    for (BvhChannel c : j.channels) {
      if (!node.bvh_channels.empty()) node.bvh_channels.push_back(' ');
      node.bvh_channels.append(channel_name(c));  // append(): GCC 12's false -Wstringop-overflow on +
    }
    s.nodes.push_back(node);
  }
  s.build_skeleton();  // BVH lists parents first: joint i is node i
  Clip clip;
  clip.name = clip_name;
  clip.sample_period = bvh.frame_time;
  const int nf = bvh.frame_count();
  const int nc = bvh.channel_count;
  std::vector<float> times(nf);
  for (int f = 0; f < nf; ++f) times[f] = static_cast<float>(f * bvh.frame_time);
  for (int i = 0; i < n && nf > 0; ++i) {
    const BvhJoint& j = bvh.joints[i];
    bool has_pos = false, has_rot = false;
    for (BvhChannel c : j.channels) (c <= BvhChannel::Zposition ? has_pos : has_rot) = true;
    Track tr, rr;
    tr.target = rr.target = s.joint_of_node[i];
    tr.path = TrackPath::Translation;
    tr.width = 3;
    rr.path = TrackPath::Rotation;
    rr.width = 4;
    tr.times = rr.times = times;
    Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
    for (int f = 0; f < nf; ++f) {
      const double* v = &bvh.frames[static_cast<size_t>(f) * nc + j.first_channel];
      // Position channels replace the offset; components without a channel are 0 (Blender).
      Eigen::Vector3d t = has_pos ? Eigen::Vector3d::Zero() : j.offset;
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      for (size_t k = 0; k < j.channels.size(); ++k) {
        const BvhChannel c = j.channels[k];
        const double deg = v[k];
        if (c <= BvhChannel::Zposition)
          t[static_cast<int>(c)] = deg;
        else
          q = q * Eigen::Quaterniond(
                      Eigen::AngleAxisd(deg * std::numbers::pi / 180, Eigen::Vector3d::Unit(static_cast<int>(c) - 3)));
      }
      q.normalize();
      if (f > 0 && q.coeffs().dot(prev.coeffs()) < 0) q.coeffs() = -q.coeffs();  // one hemisphere: clean tangents
      prev = q;
      if (has_pos) tr.values.insert(tr.values.end(), {float(t.x()), float(t.y()), float(t.z())});
      if (has_rot) rr.values.insert(rr.values.end(), {float(q.x()), float(q.y()), float(q.z()), float(q.w())});
    }
    if (has_pos) clip.tracks.push_back(std::move(tr));
    if (has_rot) clip.tracks.push_back(std::move(rr));
  }
  s.clips.push_back(std::move(clip));
  return s;
}

BvhData scene_to_bvh(const Scene& scene, const Clip* clip, const BvhExportOptions& o) {
  const EulerAxes order = parse_euler_order(o.euler_order.empty() ? "ZXY" : o.euler_order);
  const Skeleton& sk = scene.skeleton;
  const int nj = sk.size();
  BvhData bvh;
  std::vector<int> joint_of_bvh;  // BVH joint → skeleton joint
  if (o.layout) {
    // Keep the given file's joints, offsets and channel layout (same joints, same order).
    if (static_cast<int>(o.layout->joints.size()) != nj)
      throw InputError(
          scene.source, "BVH layout",
          "has " + std::to_string(o.layout->joints.size()) + " joints, the skeleton " + std::to_string(nj));
    bvh.joints = o.layout->joints;
    bvh.channel_count = o.layout->channel_count;
    for (int j = 0; j < nj; ++j) joint_of_bvh.push_back(j);
  } else {
    // Which joints animate their translation (→ 6 channels), and which leaves carry nothing
    // (→ End Sites, or dropped when they only hold a mesh).
    std::vector<char> moves(nj, 0), rotates(nj, 0), in_skin(nj, 0);
    std::vector<std::vector<int>> children(nj);
    for (int j = 0; j < nj; ++j)
      if (sk.parents[j] >= 0) children[sk.parents[j]].push_back(j);
    for (const Skin& skin : scene.skins)
      for (int node : skin.joints) in_skin[scene.joint_of_node[node]] = 1;
    if (clip)
      for (const Track& t : clip->tracks) {
        if (t.path == TrackPath::Translation) moves[t.target] = 1;
        if (t.path == TrackPath::Rotation) rotates[t.target] = 1;
      }
    // BVH nests joints, so they are written depth-first (pre-order), children in skeleton order.
    std::vector<int> bvh_of_joint(nj, -1);
    std::unordered_set<std::string> used;
    std::vector<int> stack;
    for (int j = nj - 1; j >= 0; --j)
      if (sk.parents[j] < 0) stack.push_back(j);
    while (!stack.empty()) {
      const int j = stack.back();
      stack.pop_back();
      const bool leaf = children[j].empty() && !in_skin[j] && !moves[j] && !rotates[j];
      const Node& node = scene.nodes[scene.node_of_joint[j]];
      if (leaf && node.mesh >= 0 && (sk.parents[j] >= 0 || node.skin >= 0))
        continue;  // a mesh holder (a skinned mesh's too, e.g. a stick figure), not a bone
      BvhJoint b;
      b.parent = sk.parents[j] < 0 ? -1 : bvh_of_joint[sk.parents[j]];
      b.end_site = leaf && b.parent >= 0;
      b.name = sk.names[j].empty() ? "joint" + std::to_string(j) : sk.names[j];
      for (char& c : b.name)
        if (c == ' ' || c == '\t' || c == '{' || c == '}') c = '_';
      if (b.end_site) b.name = bvh.joints[b.parent].name + "_end";
      // append(), not += "_" + …: GCC 12 reports a false -Wstringop-overflow for the latter.
      while (!b.end_site && !used.insert(b.name).second) b.name.append(1, '_').append(std::to_string(j));
      b.offset = sk.rest[j].translation.cast<double>();
      if (!b.end_site) {
        b.first_channel = bvh.channel_count;
        if (o.euler_order.empty() && !node.bvh_channels.empty()) {
          // The channels the BVH listed (validated when the glTF was read).
          std::string_view rest = node.bvh_channels;
          while (!rest.empty()) {
            const size_t sp = rest.find(' ');
            BvhChannel c;
            if (channel_from(rest.substr(0, sp), &c)) b.channels.push_back(c);
            rest = sp == std::string_view::npos ? std::string_view() : rest.substr(sp + 1);
          }
        }
        const bool has_position = std::any_of(b.channels.begin(), b.channels.end(),
                                              [](BvhChannel c) { return c <= BvhChannel::Zposition; });
        if ((sk.parents[j] < 0 || moves[j]) && !has_position)
          b.channels.insert(b.channels.begin(), {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition});
        if (std::none_of(b.channels.begin(), b.channels.end(), [](BvhChannel c) { return c >= BvhChannel::Xrotation; }))
          for (int axis : order) b.channels.push_back(static_cast<BvhChannel>(3 + axis));
        bvh.channel_count += static_cast<int>(b.channels.size());
      }
      bvh_of_joint[j] = static_cast<int>(bvh.joints.size());
      joint_of_bvh.push_back(j);
      bvh.joints.push_back(b);
      for (auto c = children[j].rbegin(); c != children[j].rend(); ++c) stack.push_back(*c);
    }
  }
  if (clip)
    for (const Track& t : clip->tracks)
      if (t.path == TrackPath::Scale) {
        warn(scene.source + ": BVH has no scale channels; the scale track of joint \"" + sk.names[t.target] +
             "\" is dropped");
        break;
      }
  // Each joint's rotation order, as its channels list it.
  const int nb = static_cast<int>(bvh.joints.size());
  std::vector<std::string> rot_order(nb);
  for (int i = 0; i < nb; ++i)
    for (BvhChannel c : bvh.joints[i].channels)
      if (c >= BvhChannel::Xrotation) rot_order[i] += "XYZ"[static_cast<int>(c) - 3];
  // Frame rate: the first track's key spacing, unless given.
  double fps = o.fps;
  if (!(fps > 0) && clip) {
    if (clip->sample_period > 0)
      fps = 1.0 / clip->sample_period;
    else
      for (const Track& t : clip->tracks)
        if (t.times.size() >= 2) {
          fps = (t.times.size() - 1) / double(t.times.back() - t.times.front());
          break;
        }
  }
  if (!(fps > 0)) fps = 30;
  bvh.frame_time = 1.0 / fps;
  double start = clip ? clip->start_time() : 0, end = clip ? clip->end_time() : 0;
  if (o.start) start = std::max(start, *o.start);
  if (o.end) end = std::min(end, *o.end);
  if (end < start) throw InputError(scene.source, "trim", "the range is empty (start after end)");
  // Times are float: allow a little slack so the last frame of a take is not lost to rounding.
  const double frames_wanted = std::floor((end - start) * fps + 1e-3) + 1;
  // The output's size is checked before any frame is made: a huge --fps (or a clip spanning
  // 1e30 s) is an error, not hours of work and gigabytes.
  if (!(frames_wanted * std::max(1, bvh.channel_count) <= limits::kMaxOutputSamples))
    throw InputError(scene.source, o.fps > 0 ? "--fps" : "clip",
                     "resampling " + std::to_string(end - start) + " s at " + std::to_string(fps) +
                         " frames/s would make " + std::to_string(frames_wanted) + " frames of " +
                         std::to_string(bvh.channel_count) + " channels, more than animkit's limit of " +
                         std::to_string(static_cast<long long>(limits::kMaxOutputSamples)) + " numbers");
  const int nf = static_cast<int>(frames_wanted);
  SamplingCursor cursor;
  if (clip) cursor.reset(*clip);
  std::vector<Transform> locals(nj);
  std::vector<std::vector<float>> weights(nj);
  std::vector<Eigen::Vector3d> prev(nb, Eigen::Vector3d::Zero());
  bvh.frames.reserve(static_cast<size_t>(nf) * bvh.channel_count);
  for (int f = 0; f < nf; ++f) {
    locals.assign(sk.rest.begin(), sk.rest.end());
    if (clip) sample_clip(*clip, static_cast<float>(start + f / fps), Extrapolation::Clamp, cursor, locals, weights);
    for (int i = 0; i < nb; ++i) {
      const BvhJoint& b = bvh.joints[i];
      const int j = joint_of_bvh[i];
      if (b.end_site || b.channels.empty()) continue;
      // glTF nodes given by a matrix keep it.
      const Node& node = scene.nodes[scene.node_of_joint[j]];
      const Transform x = node.matrix ? Transform::from_matrix(*node.matrix) : locals[j];
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      if (rot_order[i].size() == 3) {
        e = euler_from_quaternion_near(x.rotation.cast<double>(), parse_euler_order(rot_order[i]), prev[i]);
        prev[i] = e;
      }
      int r = 0;
      for (BvhChannel c : b.channels) {
        if (c <= BvhChannel::Zposition)
          bvh.frames.push_back(x.translation[static_cast<int>(c)]);
        else
          bvh.frames.push_back(e[r++] * 180 / std::numbers::pi);
      }
    }
  }
  return bvh;
}

}  // namespace animkit
