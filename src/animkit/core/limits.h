#pragma once
// The documented limits on what animkit reads (README "Security and limits"). Each bound is
// far above any real asset and keeps a crafted file from exhausting the stack or memory.
#include <cstddef>
#include <string>

namespace animkit::limits {

/// JSON (glTF, marker sets, IK chains): arrays and objects nest at most this deep.
constexpr int kMaxJsonDepth = 128;
/// JSON: at most this many values (numbers, strings, literals, arrays, objects) in one document.
constexpr size_t kMaxJsonValues = size_t(1) << 22;
/// XML (OpenSim models and setup files): elements nest at most this deep.
constexpr int kMaxXmlDepth = 256;
/// Node, joint and body hierarchies (glTF nodes, BVH joints, OpenSim bodies): at most this
/// many levels from a root to a leaf.
constexpr int kMaxHierarchyDepth = 1024;
/// Decoded glTF accessor data, in bytes: at most this multiple of the bytes read (the file and
/// its external buffers), plus kDecodeAllowance.
constexpr size_t kDecodeMultiple = 24;
constexpr size_t kDecodeAllowance = size_t(256) << 20;
/// Samples that one resampling or rendering job may produce (frames × joints, or frames).
constexpr double kMaxOutputSamples = double(size_t(1) << 26);
/// Threads that one job may ask for (more are an error; a failure to start them falls back).
constexpr int kMaxThreads = 1024;

/// Checks the structure of a JSON text without building it: nesting depth and value count
/// (iteratively, no allocation). Throws InputError naming `file` and the byte offset where a
/// limit is passed; syntax errors are left to the parser.
void check_json_structure(const unsigned char* bytes, size_t size, const std::string& file);

}  // namespace animkit::limits
