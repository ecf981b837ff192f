#pragma once
// The static kinematic model IK solves over (Pinocchio's Model): joints parent-before-child,
// each a fixed placement in its parent's frame followed by a motion (hinge, slide, ball, free
// or none), with axes and limits. Built from an animkit Skeleton or a chain description; the
// per-solve buffers live in ik::Workspace (kinematics.h).
//
// Configuration q (size nq) and tangent vectors dq (size nv), per joint:
//   Fixed  nq 0 nv 0
//   Hinge  nq 1 nv 1  angle (rad) about `axis`
//   Slide  nq 1 nv 1  displacement along `axis`
//   Ball   nq 4 nv 3  unit quaternion x,y,z,w (w last, as glTF); dq is a rotation vector in
//                     the joint's own (moving) frame: q ← q · exp(dq)
//   Free   nq 7 nv 6  translation (3, in the placement frame) then a ball (4); dq = (dt, dω)
// Doubles throughout: the solvers need the precision, animkit's float data converts at the
// boundary (skeleton_ik.h).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "animkit/core/euler.h"

namespace animkit::ik {

enum class JointType : unsigned char { Fixed, Hinge, Slide, Ball, Free };

const char* to_string(JointType t);
int joint_nq(JointType t);
int joint_nv(JointType t);

/// Limits of a ball joint's rotation (relative to its placement).
struct BallLimits {
  enum class Kind : unsigned char {
    None,        ///< any rotation
    SwingTwist,  ///< rotation = swing · twist: twist about `twist_axis` in [twist_min, twist_max],
                 ///< swing (about an axis ⟂ twist_axis) at most `swing_max`
    Euler,       ///< intrinsic Euler angles in `euler_axes` order, each in [euler_min, euler_max]
  };
  Kind kind = Kind::None;
  Eigen::Vector3d twist_axis = Eigen::Vector3d::UnitY();  ///< unit, in the joint frame (the bone direction)
  double swing_max = M_PI;
  double twist_min = -M_PI, twist_max = M_PI;
  EulerAxes euler_axes{2, 0, 1};  ///< 0 = X, 1 = Y, 2 = Z; {2,0,1} means R = Rz·Rx·Ry (core/euler.h)
  Eigen::Vector3d euler_min = Eigen::Vector3d::Constant(-M_PI), euler_max = Eigen::Vector3d::Constant(M_PI);
};

struct Joint {
  std::string name;
  int parent = -1;  ///< index of the parent joint (< this joint's index), or -1
  JointType type = JointType::Ball;
  /// Fixed placement in the parent's frame (applied before the motion).
  Eigen::Vector3d origin_translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond origin_rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          ///< hinge/slide axis, unit, in the joint frame
  double lower = -std::numeric_limits<double>::infinity();  ///< hinge/slide range
  double upper = std::numeric_limits<double>::infinity();
  BallLimits ball;  ///< ball and free joints
  /// Translation range of a free joint, per axis of the placement frame.
  Eigen::Vector3d translation_lower = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d translation_upper = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());

  // Set by Model::finalize().
  Eigen::Matrix3d origin_matrix = Eigen::Matrix3d::Identity();  ///< origin_rotation as a matrix (FK hot path)
  int iq = 0, iv = 0;                                           ///< offsets into q and dq
  int nq = 0, nv = 0;
  int axis_index = -1;   ///< hinge/slide: k when `axis` is ±e_k (the FK then turns two columns), else -1
  double axis_sign = 1;  ///< the sign of that axis
};

struct Model {
  std::vector<Joint> joints;  ///< parent before child
  int nq = 0, nv = 0;
  Eigen::VectorXd neutral;     ///< the rest configuration (angles 0, identity rotations)
  std::vector<int> dof_joint;  ///< joint owning each tangent coordinate (size nv)
  std::vector<int>
      dof_qindex;  ///< q index of each box-limited tangent coordinate (hinge, slide, free translation), else -1
  Eigen::Matrix<double, Eigen::Dynamic, 1> dof_lower,
      dof_upper;  ///< box limits per tangent coordinate of hinge/slide/free-translation DOFs (±inf elsewhere)

  int size() const { return static_cast<int>(joints.size()); }
  /// Index of the joint with this name, or -1.
  int find(std::string_view name) const;
  /// Appends a joint (parent must precede it) and returns its index. Call finalize() after
  /// the last one.
  int add_joint(Joint j);
  /// Validates (parents precede children, unit axes, lower ≤ upper, finite placements) and
  /// computes the q/dq layout and `neutral`. Throws InputError naming the joint.
  void finalize();
  /// True if joint `ancestor` is `j` or on the path from `j` to its root.
  bool is_ancestor(int ancestor, int j) const;
};

// ------------------------------------------------------------------------------------------
// Chain descriptions (URDF-like serial chains; io/ik_chains.h reads them from chains.json).

struct ChainJoint {
  std::string name;
  bool prismatic = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d origin_xyz = Eigen::Vector3d::Zero();
  Eigen::Quaterniond origin_rotation = Eigen::Quaterniond::Identity();
  double lower = -std::numeric_limits<double>::infinity(), upper = std::numeric_limits<double>::infinity();
};

struct ChainDescription {
  std::string name;
  std::vector<ChainJoint> joints;
  Eigen::Vector3d tip_xyz = Eigen::Vector3d::Zero();
  Eigen::Quaterniond tip_rotation = Eigen::Quaterniond::Identity();
  std::vector<double> seed_mid;  ///< start configuration (one value per joint), may be empty
  std::string targets_file;
};

/// A serial model: one hinge (or slide) per chain joint, then a Fixed joint named "tip" at the
/// tip transform (the natural end effector).
Model model_from_chain(const ChainDescription& chain);

/// Roll-pitch-yaw as URDF defines it: R = Rz(yaw)·Ry(pitch)·Rx(roll).
Eigen::Quaterniond quaternion_from_rpy(double roll, double pitch, double yaw);

}  // namespace animkit::ik
