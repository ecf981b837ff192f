#pragma once
// OpenSim models (.osim, OpenSim 4 XML): the body tree, each joint's frames and its placement
// at the default coordinate values, and the model's markers — what a marker-driven solve needs.
// Muscles, geometry, constraints and the joints' own degrees of freedom are not read: animkit's
// solver gives every body a ball joint (the root a free one) at the OpenSim joint's centre.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "animkit/scene/scene.h"

namespace animkit {

struct OsimJoint {
  std::string name, type;                                            ///< e.g. "hip_r", "CustomJoint"
  std::string parent_body, child_body;                               ///< "ground" for the ground
  Eigen::Isometry3d parent_offset = Eigen::Isometry3d::Identity();   ///< joint frame F in the parent body
  Eigen::Isometry3d child_offset = Eigen::Isometry3d::Identity();    ///< joint frame M in the child body
  Eigen::Isometry3d default_motion = Eigen::Isometry3d::Identity();  ///< M in F at the default coordinates
  int line = 0;
};

struct OsimMarker {
  std::string name, body;
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< in the body's frame, metres
};

struct OsimModel {
  std::string name;
  std::vector<std::string> bodies;
  std::vector<OsimJoint> joints;
  std::vector<OsimMarker> markers;
};

OsimModel parse_osim(const char* text, size_t size, const std::string& file);
OsimModel load_osim(const std::string& path);

/// The marker weights of an OpenSim IK task set (an IKTaskSet anywhere in the file: a tasks
/// file or a Setup_IK.xml): marker name → weight, 0 where the task is not applied.
std::vector<std::pair<std::string, double>> parse_osim_marker_weights(const char* text, size_t size,
                                                                      const std::string& file);
std::vector<std::pair<std::string, double>> load_osim_marker_weights(const std::string& path);

/// A skeleton with one joint per body (named after the body), its frame at the body's joint
/// frame M (the OpenSim joint's centre), rest pose = the model at its default coordinates,
/// metres. Bodies are ordered parents first.
Scene osim_to_scene(const OsimModel& model, const std::string& file);

/// Where each model marker sits on that skeleton: the joint and the offset in its frame.
struct OsimMarkerPlacement {
  std::string name;
  int joint = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};
std::vector<OsimMarkerPlacement> osim_marker_placements(const OsimModel& model, const Skeleton& skeleton,
                                                        const std::string& file);

}  // namespace animkit
