#pragma once
// Helpers shared by the skeleton, clips, deform, scene, io and cli tests: temporary
// directories, files, running commands, JSON, bounding boxes, warnings, expected errors.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <mutex>
#include <string>
#include <vector>

#include "animkit/core/error.h"
#include "animkit/scene/pose.h"

namespace animkit::test {

namespace fs = std::filesystem;

// ------------------------------------------------------------------------------------------
// Paths.

inline std::string shared_path(const std::string& rel) { return std::string(ANIMKIT_SHARED_DIR) + "/" + rel; }
inline std::string gltf_asset(const std::string& rel) { return shared_path("data/gltf/" + rel); }
inline std::string source_path(const std::string& rel) { return std::string(ANIMKIT_SOURCE_DIR) + "/" + rel; }
inline std::string cli_path() { return ANIMKIT_CLI_PATH; }

// ------------------------------------------------------------------------------------------
// Files.

/// A fresh directory under the system temp dir, removed (with its contents) on destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "animkit-test-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  /// Names of the entries in the directory, sorted.
  std::vector<std::string> list() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path_)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  fs::path path_;
};

inline std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::string read_text(const std::string& path) {
  const auto b = read_bytes(path);
  return std::string(b.begin(), b.end());
}

inline void write_bytes(const std::string& path, const void* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw std::runtime_error("cannot write " + path);
}
inline void write_bytes(const std::string& path, const std::vector<unsigned char>& b) {
  write_bytes(path, b.data(), b.size());
}
inline void write_text(const std::string& path, const std::string& s) { write_bytes(path, s.data(), s.size()); }

inline nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_text(path)); }
inline void write_json(const std::string& path, const nlohmann::json& j) { write_text(path, j.dump()); }

inline std::string base64_encode(const std::vector<unsigned char>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (in[i] << 16) | (in[i + 1] << 8) | in[i + 2];
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = in[i] << 16;
    out += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = (in[i] << 16) | (in[i + 1] << 8);
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
  }
  return out;
}

inline std::vector<unsigned char> base64_decode(const std::string& in) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<unsigned char> out;
  unsigned acc = 0;
  int bits = 0;
  for (char c : in) {
    const int v = val(c);
    if (v < 0) continue;  // padding, whitespace
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

/// A .gltf file's JSON and its buffers (data URIs or files beside it), read without animkit or
/// tinygltf: an independent decoder for small checks (float accessors only, strides honoured).
struct RawGltf {
  nlohmann::json json;
  std::vector<std::vector<unsigned char>> buffers;

  static RawGltf load(const std::string& path) {
    RawGltf g;
    g.json = read_json(path);
    for (const auto& b : g.json["buffers"]) {
      const std::string uri = b["uri"];
      const auto comma = uri.find(',');
      if (uri.rfind("data:", 0) == 0)
        g.buffers.push_back(base64_decode(uri.substr(comma + 1)));
      else
        g.buffers.push_back(read_bytes((fs::path(path).parent_path() / uri).string()));
    }
    return g;
  }
  /// Components per element of an accessor type.
  static int components(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT4") return 16;
    throw std::runtime_error("unsupported type " + type);
  }
  /// A float accessor's values, count × components.
  std::vector<float> floats(int accessor) const {
    const auto& a = json["accessors"][accessor];
    if (a["componentType"] != 5126) throw std::runtime_error("not a float accessor");
    const auto& bv = json["bufferViews"][a["bufferView"].get<int>()];
    const int nc = components(a["type"]);
    const size_t stride = bv.value("byteStride", nc * 4);
    const size_t base = bv.value("byteOffset", 0) + a.value("byteOffset", 0);
    const auto& buf = buffers[bv["buffer"].get<int>()];
    std::vector<float> out;
    for (size_t i = 0; i < a["count"].get<size_t>(); ++i)
      for (int c = 0; c < nc; ++c) {
        float f;
        std::memcpy(&f, buf.data() + base + i * stride + 4 * c, 4);
        out.push_back(f);
      }
    return out;
  }
  /// Byte offset of an accessor's first element inside its buffer.
  size_t byte_offset(int accessor) const {
    const auto& a = json["accessors"][accessor];
    const auto& bv = json["bufferViews"][a["bufferView"].get<int>()];
    return bv.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
  }
};

// ------------------------------------------------------------------------------------------
// Commands.

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct CommandResult {
  int exit_code = -1;  ///< the process's exit status, or -1 if it did not exit normally
  std::string out, err;
};

/// Runs a shell command line, capturing stdout and stderr in full.
inline CommandResult run_command(const std::string& command) {
  TempDir capture;
  const std::string out = capture.file("stdout"), err = capture.file("stderr");
  const int status =
      std::system((command + " >" + shell_quote(out) + " 2>" + shell_quote(err) + " </dev/null").c_str());
  CommandResult r;
  r.exit_code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

/// Runs a command and returns its stdout (for large outputs: streamed, not via a file).
inline std::string command_stdout(const std::string& command, int* exit_code = nullptr) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (!p) throw std::runtime_error("popen failed: " + command);
  char buf[1 << 16];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  if (exit_code) *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

/// Runs the animkit binary with the given (already quoted) arguments.
inline CommandResult run_cli(const std::string& args) { return run_command(shell_quote(cli_path()) + " " + args); }

// ------------------------------------------------------------------------------------------
// The independent reference (tools/reference: three.js poser, Khronos validator, three-vrm's
// spring-bone and node-constraint packages).

/// Empty if `node` and tools/reference/node_modules are there; otherwise what is missing.
inline std::string reference_tool_problem() {
  if (std::system("command -v node >/dev/null 2>&1") != 0) return "node (Node.js) is not on PATH";
  for (const char* m : {"three", "gltf-validator", "@pixiv/three-vrm-springbone", "@pixiv/three-vrm-node-constraint"})
    if (!fs::exists(source_path(std::string("tools/reference/node_modules/") + m + "/package.json")))
      return std::string("tools/reference/node_modules/") + m + " is missing";
  return {};
}

inline bool skip_reference_requested() {
  const char* s = std::getenv("ANIMKIT_SKIP_REFERENCE");
  return s && std::string(s) == "1";
}

/// In a test body: FAIL if the reference tool is missing (CI installs it; a silent skip would
/// hide regressions), or GTEST_SKIP when ANIMKIT_SKIP_REFERENCE=1 says so.
#define ANIMKIT_REQUIRE_REFERENCE_TOOL()                                                                   \
  do {                                                                                                     \
    const std::string why_ = ::animkit::test::reference_tool_problem();                                    \
    if (!why_.empty()) {                                                                                   \
      if (::animkit::test::skip_reference_requested())                                                     \
        GTEST_SKIP() << "reference tool unavailable (" << why_ << ") and ANIMKIT_SKIP_REFERENCE=1 is set"; \
      FAIL() << "reference tool unavailable: " << why_                                                     \
             << ". Run `bash tools/reference/check_setup.sh` (or set ANIMKIT_SKIP_REFERENCE=1 to skip).";  \
    }                                                                                                      \
  } while (0)

// ------------------------------------------------------------------------------------------
// Geometry.

/// Bounding box of N×3 data.
struct Bounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  void add(double x, double y, double z) {
    lo = lo.cwiseMin(Eigen::Vector3d(x, y, z));
    hi = hi.cwiseMax(Eigen::Vector3d(x, y, z));
  }
  void add(const Points& p) {
    for (Eigen::Index r = 0; r < p.rows(); ++r) add(p(r, 0), p(r, 1), p(r, 2));
  }
  bool empty() const { return !(lo.x() <= hi.x()); }
  double diagonal() const { return empty() ? 0.0 : (hi - lo).norm(); }
};

inline double bbox_diagonal(const Points& p) {
  Bounds b;
  b.add(p);
  return b.diagonal();
}

/// Diagonal of the box around every posed vertex of a posed scene.
inline double bbox_diagonal(const PosedScene& posed) {
  Bounds b;
  for (const PosedMesh& m : posed.meshes)
    for (const PosedPrimitive& p : m.primitives) b.add(p.positions);
  return b.diagonal();
}

/// Pose with no clip (bind / rest pose) of a scene, with default options.
inline PosedScene rest_pose(const Scene& scene) {
  PoseWorkspace ws;
  PosedScene out;
  pose_scene(scene, nullptr, 0.0f, {}, ws, out);
  return out;
}

inline bool all_finite(const PosedScene& p) {
  for (const Mat4& m : p.node_world)
    if (!m.allFinite()) return false;
  for (const PosedMesh& m : p.meshes)
    for (const PosedPrimitive& pp : m.primitives)
      if (!pp.positions.allFinite() || !pp.normals.allFinite()) return false;
  return true;
}

/// Largest |a − b| over every node matrix and vertex position of two poses of the same scene.
inline double max_pose_difference(const PosedScene& a, const PosedScene& b) {
  double d = 0;
  EXPECT_EQ(a.node_world.size(), b.node_world.size());
  for (size_t i = 0; i < std::min(a.node_world.size(), b.node_world.size()); ++i)
    d = std::max(d, static_cast<double>((a.node_world[i] - b.node_world[i]).cwiseAbs().maxCoeff()));
  EXPECT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t m = 0; m < std::min(a.meshes.size(), b.meshes.size()); ++m) {
    EXPECT_EQ(a.meshes[m].primitives.size(), b.meshes[m].primitives.size());
    for (size_t p = 0; p < std::min(a.meshes[m].primitives.size(), b.meshes[m].primitives.size()); ++p) {
      const Points& pa = a.meshes[m].primitives[p].positions;
      const Points& pb = b.meshes[m].primitives[p].positions;
      EXPECT_EQ(pa.rows(), pb.rows());
      if (pa.rows() == pb.rows() && pa.rows() > 0)
        d = std::max(d, static_cast<double>((pa - pb).cwiseAbs().maxCoeff()));
    }
  }
  return d;
}

// ------------------------------------------------------------------------------------------
// Errors and warnings.

/// Runs f, expects an animkit::InputError whose what() contains every fragment; returns what().
inline std::string expect_input_error(const std::function<void()>& f, std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& frag : fragments)
      EXPECT_NE(msg.find(frag), std::string::npos) << "expected \"" << frag << "\" in: " << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected animkit::InputError, got another exception: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return {};
}

/// Captures animkit::warn() messages while alive (a ScopedWarningHandler over its own list).
class WarningCapture {
 public:
  WarningCapture()
      : scope_([this](const std::string& m) {
          const std::lock_guard<std::mutex> lock(mutex_);
          messages_.push_back(m);
        }) {}
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::mutex mutex_;
  std::vector<std::string> messages_;
  ScopedWarningHandler scope_;  // last: opened after, closed before, the list it fills
};

inline bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

}  // namespace animkit::test
