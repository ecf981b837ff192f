#include "animkit/mocap/joint_freedom.h"

#include <Eigen/Geometry>
#include <cmath>

namespace animkit::mocap {

std::vector<JointFreedom> asf_joint_freedoms(const AsfData& asf, const Skeleton& sk) {
  std::vector<JointFreedom> out(sk.size());
  const double angle = asf.degrees ? M_PI / 180 : 1.0;
  for (int j = 0; j < sk.size(); ++j) {
    const std::string& name = sk.names[j];
    const int b = asf.find(name);
    if (b < 0) {
      // A bone's tip carries nothing that turns; the root is free whatever this says.
      if (name.size() > 4 && name.compare(name.size() - 4, 4, "_end") == 0) out[j].kind = JointFreedom::Kind::Fixed;
      continue;
    }
    const AsfBone& bone = asf.bones[b];
    std::vector<int> axes;
    for (AsfDof d : bone.dof)
      if (d == AsfDof::Rx || d == AsfDof::Ry || d == AsfDof::Rz) axes.push_back(static_cast<int>(d));
    if (axes.empty()) {
      out[j].kind = JointFreedom::Kind::Fixed;
    } else if (axes.size() == 1) {
      // The bone's local frame C (its `axis` angles, the first listed applied first): a turn
      // about local axis k is a turn about C e_k in the node's frame (world axes at rest).
      Eigen::Quaterniond c = Eigen::Quaterniond::Identity();
      for (int k = 0; k < 3; ++k)
        c = Eigen::Quaterniond(Eigen::AngleAxisd(bone.axis[k] * angle, Eigen::Vector3d::Unit(bone.axis_order[k]))) * c;
      out[j].kind = JointFreedom::Kind::Hinge;
      out[j].axis = c * Eigen::Vector3d::Unit(axes[0]);
    }
  }
  return out;
}

std::vector<JointFreedom> skeleton_joint_freedoms(const SkeletonSource& source) {
  return source.asf ? asf_joint_freedoms(*source.asf, source.scene.skeleton) : std::vector<JointFreedom>{};
}

}  // namespace animkit::mocap
