#pragma once
// Acclaim ASF/AMC (the CMU motion-capture database's native format): the skeleton (.asf), its
// motion (.amc) and their conversion to animkit's Scene.
//
// Conventions (the Acclaim 1.10 definition; checked against the cgspeed BVH conversion of CMU
// 01_01, tests/io/asf_test.cpp):
// - Rotations are applied in the order listed: "axis 0 0 20 XYZ" and "dof rx ry rz" both mean
//   R = Rz · Ry · Rx (X first). Angles are in the ASF's `:units angle` (deg unless it says rad)
//   for `axis`, the root's `orientation` and `limits`, and in the AMC's :DEGREES / :RADIANS for
//   the motion (the ASF's unit when the AMC names none).
// - A bone's `direction` (normalised as read) is in world axes at rest; `axis` gives its local
//   frame C. The motion M of the bone's rotation dof (about its local axes) rotates it as
//   L = C · M · C⁻¹ after its parent. A bone starts where its parent ends (the root's
//   position for the root's children) and ends `length` further along its direction.
// - The root: world translation = `position` + (TX, TY, TZ); world rotation =
//   R(`orientation`, in the root's `axis` order) · R(RX, RY, RZ in `order`), i.e. the preset
//   orientation offsets the whole motion.
// - Bone translation dof tx ty tz move the bone's start along its local axes (C); `l` adds to
//   its length. (CMU uses neither.)
//
// Units: lengths stay in the file's own unit, as the BVH reader keeps its file's. Per
// `:units length L`, a file unit is 1/L inch, i.e. 0.0254 / L metres (AsfData::metres_per_unit;
// CMU: L = 0.45, 0.05644 m, the scale of CMU's BVH conversions), which is what
// `solve --skeleton-units` takes for such a skeleton.
#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "animkit/scene/scene.h"

namespace animkit {

enum class AsfDof : unsigned char { Rx, Ry, Rz, Tx, Ty, Tz, L };

/// "rx", "tz", "l", ... (lower case, as ASF files write them).
const char* to_string(AsfDof d);

struct AsfBone {
  std::string name;
  int id = 0;                 ///< the file's `id` (0 when absent); animkit uses the order, not the id
  int parent = -1;            ///< index into AsfData::bones; -1: the root (set by :hierarchy)
  std::vector<int> children;  ///< indices into AsfData::bones, in :hierarchy order
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< unit (or zero), world axes at rest
  double length = 0;                                    ///< in the file's length unit
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();       ///< the local frame's angles, as written
  std::array<int, 3> axis_order{0, 1, 2};               ///< axes of `axis`, the first applied first
  std::vector<AsfDof> dof;                              ///< the AMC's columns for this bone, in order
  /// One (min, max) per dof, as written: angles in the ASF's angle unit, lengths in its length
  /// unit, ±infinity where the file says -inf / inf. Empty when the bone has no `limits`.
  std::vector<std::pair<double, double>> limits;
  int line = 0;  ///< the line of its "begin"
};

struct AsfRoot {
  /// The AMC's root columns and the order its rotations apply in (default TX TY TZ RX RY RZ).
  std::vector<AsfDof> order{AsfDof::Tx, AsfDof::Ty, AsfDof::Tz, AsfDof::Rx, AsfDof::Ry, AsfDof::Rz};
  std::array<int, 3> axis_order{0, 1, 2};  ///< order of the `orientation` angles
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d orientation = Eigen::Vector3d::Zero();  ///< in the ASF's angle unit
};

struct AsfData {
  std::string file;             ///< for messages
  std::string version, name;    ///< :version, :name as written
  double mass = 1, length = 1;  ///< :units mass and length (a file unit is 1/length inch)
  bool degrees = true;          ///< :units angle (deg unless "rad")
  AsfRoot root;
  std::vector<AsfBone> bones;      ///< in the file's :bonedata order
  std::vector<int> root_children;  ///< the root's bones, in :hierarchy order

  /// Metres per file length unit: 0.0254 / length (an Acclaim length unit is 1/length inch).
  double metres_per_unit() const { return 0.0254 / length; }
  /// Index of the bone with this name, or -1.
  int find(std::string_view bone) const;
  /// Degrees of freedom: the root's order plus every bone's dof.
  int dof_count() const;
};

/// Parses ASF text. Errors (InputError) name the file and "line N": an unknown keyword in
/// :units, :root, a bone or :hierarchy, a bone the hierarchy names that :bonedata lacks, a bone
/// with two parents, a cycle, a bone the hierarchy leaves out, bones nested deeper than
/// animkit's 1024 levels, a limit count that does not match the dof, non-finite numbers (limits
/// may be ±inf). Unknown top-level sections are skipped with a warning. Linear in the size.
AsfData parse_asf(const char* text, size_t size, const std::string& name);
AsfData load_asf(const std::string& path);

/// An AMC's frames, read against the skeleton that gives each bone's columns.
struct AmcData {
  std::string file;              ///< for messages
  bool degrees = true;           ///< :DEGREES / :RADIANS, else the ASF's angle unit
  bool fully_specified = false;  ///< :FULLY-SPECIFIED: every frame lists the root and every bone with dof
  int first_frame = 1;           ///< the number of the first frame (CMU: 1); numbers count up by one
  int channel_count = 0;         ///< root columns + every bone's dof
  std::vector<int> bone_column;  ///< first column of each AsfData bone; the root's columns come first
  std::vector<double> values;    ///< frame_count × channel_count, as written (angles in the AMC's unit)
  std::vector<int> lines;        ///< the line of each frame's number
  int frame_count() const { return static_cast<int>(lines.size()); }
};

/// Parses AMC text against `asf`. Errors name the file and the line: a bone the ASF lacks (with
/// the closest names), a line whose value count is not the bone's dof count, a bone twice in a
/// frame, a :FULLY-SPECIFIED frame without a bone, frame numbers that do not count up by one,
/// non-finite numbers, no frames. Without :FULLY-SPECIFIED a bone a frame leaves out keeps its
/// previous values (0 in the first frame). Memory is bounded by the file's size.
AmcData parse_amc(const char* text, size_t size, const AsfData& asf, const std::string& name);
AmcData load_amc(const std::string& path, const AsfData& asf);

/// Where an AMC's skeleton is by CMU's naming, in the order tried: the part of the file's stem
/// before its last '_' with .asf, in the same folder ("…/01.asf" for "…/01_01.amc"), then the
/// whole stem with .asf ("walk.asf" for "walk.amc").
std::vector<std::string> asf_candidates_for_amc(const std::string& amc_path);
/// `asf` when given, else the first candidate that exists; InputError naming the AMC, the
/// paths tried and --asf when none does.
std::string find_asf_for_amc(const std::string& amc_path, const std::string& asf = "");

struct AcclaimSceneOptions {
  double fps = 120;       ///< an AMC holds no rate: CMU captured at 120 Hz
  std::string clip_name;  ///< default: the AMC's file stem
};

/// The skeleton as a Scene: a node "root", then one node per bone (parents first, children in
/// :hierarchy order), the bone's node at its start (its parent's end), and after each bone
/// without children a node "<bone>_end" at its end (as the BVH reader names End Sites), so that
/// every bone's end is a node. Rest: every rotation identity except the root's (its preset
/// orientation), so node frames are world axes at rest. With `amc`, one clip: a key per frame
/// (frame k at k / fps seconds), LINEAR unit-quaternion rotation tracks (C · M · C⁻¹) for the
/// root and every bone with rotation dof, translation tracks for the root and where tx ty tz or
/// l move a node. Lengths in the file's unit (see above).
Scene asf_to_scene(const AsfData& asf, const AmcData* amc, const AcclaimSceneOptions& options = {});

/// An .asf (its rest pose, no clip) or an .amc with its skeleton (`asf`, or beside it by
/// find_asf_for_amc), as a Scene whose source is `path`.
Scene load_acclaim_scene(const std::string& path, const std::string& asf = "", double fps = 120);

}  // namespace animkit
