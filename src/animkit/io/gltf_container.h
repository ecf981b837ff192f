#pragma once
// The glTF container before tinygltf sees it (private to io): a GLB's header and chunks, the
// JSON's offsets as written, and the external files a glTF may read — resolved, confined to its
// folder, sized — with the file-system callbacks that let tinygltf read only those.
#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

#include "animkit/io/gltf.h"

namespace animkit::detail {

inline std::string idx(const char* what, size_t i) { return std::string(what) + "[" + std::to_string(i) + "]"; }

// The external files a glTF may read: each buffers[i].uri resolved against the folder that holds
// the file (percent-encoding decoded, "..", and symbolic links followed) and required to stay
// inside it unless the caller allows external URIs; images[i].uri is checked by the same rule
// (their pixels are not read). tinygltf then reads only the files listed here.
struct ExternalFiles {
  std::string base_dir;
  std::map<std::string, std::string> by_request;  // the path tinygltf asks for → the file to read
  size_t bytes = 0;                               // their total size
  std::vector<std::string> image_files;           // images[i]: the file its uri names, or ""
  nlohmann::json json;                            // the document as parsed
};

/// Parses the JSON (depth and value count checked first), checks offsets and counts as written,
/// and resolves every buffers[i].uri and images[i].uri (InputError naming the JSON path).
ExternalFiles resolve_external_files(const unsigned char* json, size_t size, size_t json_offset, const std::string& name,
                                     const std::string& base_dir, const GltfReadOptions& options);

/// tinygltf's file-system hooks over `files`: only the admitted files exist, nothing is written.
tinygltf::FsCallbacks admitted_file_callbacks(ExternalFiles* files);

/// What drawing needs of the materials, and each primitive's material (InputError on a bad one).
void read_materials(const tinygltf::Model& m, const std::string& file, Scene& s);
/// Node extras {"animkit_bvh_channels": "Xposition ... Yrotation"} into Node::bvh_channels.
void read_bvh_channels(const tinygltf::Model& m, const std::string& file, Scene& s);

/// Animation extras {"animkit_frame_time": seconds} (a BVH's Frame Time) into Clip::sample_period.
void read_clip_rates(const tinygltf::Model& m, Scene& s);

/// The GLB header and chunk headers (glTF 2.0 §4.4), errors at their byte offsets.
void check_glb_chunks(const unsigned char* bytes, uint32_t declared, const std::string& name);

}  // namespace animkit::detail
