#pragma once
// Biovision BVH: reader, writer, and conversion to and from animkit's Scene.
//
// Conventions (documented in README): Euler channels are applied in the order listed, so
// "Zrotation Xrotation Yrotation" means R = Rz · Rx · Ry (degrees). Position channels give the
// joint's translation relative to its parent and replace its OFFSET, missing components 0 (as Blender reads them; for
// the usual root with OFFSET 0 0 0 every reading agrees). Each End Site becomes a joint named
// "<parent>_end" with no channels, placed where it appears in the file.
#include <optional>
#include <string>
#include <vector>

#include "animkit/scene/scene.h"

namespace animkit {

enum class BvhChannel : unsigned char { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

struct BvhJoint {
  std::string name;
  int parent = -1;  ///< index into BvhData::joints, parent before child
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<BvhChannel> channels;
  bool end_site = false;  ///< an "End Site" (no channels, no children)
  int first_channel = 0;  ///< column of its first channel in a frame
};

struct BvhData {
  std::vector<BvhJoint> joints;  ///< in file order
  double frame_time = 1.0 / 30;
  int channel_count = 0;
  std::vector<double> frames;  ///< frame_count × channel_count, row-major
  int frame_count() const { return channel_count ? static_cast<int>(frames.size() / channel_count) : 0; }
};

/// Parses BVH text. Errors (InputError) carry "line N". Streams: time linear in the size.
BvhData parse_bvh(const char* text, size_t size, const std::string& name);
BvhData load_bvh(const std::string& path);

/// Writes BVH text (tabs, "%.6f" numbers). Reading and writing back a file animkit wrote
/// reproduces it byte for byte.
std::string format_bvh(const BvhData& bvh);
void save_bvh(const BvhData& bvh, const std::string& path);

/// A BVH as a Scene: one node per joint (End Sites included), rest translations from OFFSET,
/// one clip (named after the file) with a LINEAR rotation track per rotating joint and a
/// LINEAR translation track per joint with position channels, one key per frame.
Scene bvh_to_scene(const BvhData& bvh, const std::string& clip_name);

struct BvhExportOptions {
  /// Rotation channel order written for every joint; empty: each joint's own (the channels a
  /// BVH listed, kept through glTF in Node::bvh_channels), ZXY for joints without them.
  std::string euler_order;
  double fps = 0;                    ///< 0: the clip's own frame rate (sample_period or key spacing)
  std::optional<double> start, end;  ///< trim (seconds, clip time); default: the whole clip
  const BvhData* layout = nullptr;   ///< keep this file's joints, offsets and channel orders
};

/// Samples `clip` of `scene` at a fixed rate into BVH: the node hierarchy (nodes without
/// children that are not joints of a skin and carry no animation become End Sites), root(s)
/// with 6 channels, joints whose translation is animated with 6, others with 3.
BvhData scene_to_bvh(const Scene& scene, const Clip* clip, const BvhExportOptions& options);

}  // namespace animkit
