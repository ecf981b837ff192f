#pragma once
// OpenSim models (.osim, OpenSim 4 XML): the body tree, each joint's frames, its coordinates
// and transform axes (CustomJoint's SpatialTransform; Pin, Slider, Universal, Ball, Gimbal,
// Free, Planar and Weld joints as the axes they stand for), the coordinate couplers, and the
// model's markers. Muscles, geometry and other constraints are not read.
#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

#include "animkit/scene/scene.h"
#include "animkit/skeleton/coordinate_model.h"

namespace animkit {

struct OsimCoordinate {
  std::string name;
  double default_value = 0;
  double min = -std::numeric_limits<double>::infinity(), max = std::numeric_limits<double>::infinity();
  bool clamped = false, locked = false;
  int line = 0;
};

/// A transform axis as the file gives it: driven by the named coordinate ("" for a constant).
struct OsimAxis {
  bool rotation = true;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, in the joint frame F
  std::string coordinate;
  CoordinateFunction function;
  int line = 0;
};

/// CoordinateCouplerConstraint: dependent = function(independent).
struct OsimCoupler {
  std::string name, dependent, independent;
  CoordinateFunction function;
  int line = 0;
};

struct OsimJoint {
  std::string name, type;                                            ///< e.g. "hip_r", "CustomJoint"
  std::string parent_body, child_body;                               ///< "ground" for the ground
  Eigen::Isometry3d parent_offset = Eigen::Isometry3d::Identity();   ///< joint frame F in the parent body
  Eigen::Isometry3d child_offset = Eigen::Isometry3d::Identity();    ///< joint frame M in the child body
  Eigen::Isometry3d default_motion = Eigen::Isometry3d::Identity();  ///< M in F at the default coordinates
  std::vector<OsimCoordinate> coordinates;
  std::vector<OsimAxis> axes;  ///< translations add along theirs, rotations compose in order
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
  std::vector<OsimCoupler> couplers;
};

OsimModel parse_osim(const char* text, size_t size, const std::string& file);
OsimModel load_osim(const std::string& path);

/// The marker weights of an OpenSim IK task set (an IKTaskSet anywhere in the file: a tasks
/// file or a Setup_IK.xml): marker name → weight, 0 where the task is not applied.
std::vector<std::pair<std::string, double>> parse_osim_marker_weights(const char* text, size_t size,
                                                                      const std::string& file);
std::vector<std::pair<std::string, double>> load_osim_marker_weights(const std::string& path);

/// The coordinate tasks of an OpenSim IK task set (IKCoordinateTask: a coordinate pulled towards
/// its default value or a given one with a weight; not applied: weight 0). A task whose value
/// comes from a file is an error naming it.
struct OsimCoordinateTask {
  std::string name;
  double weight = 1;
  bool default_value = true;  ///< the coordinate's default; else `value`
  double value = 0;           ///< radians or metres, as the model's coordinates
};
std::vector<OsimCoordinateTask> parse_osim_coordinate_tasks(const char* text, size_t size, const std::string& file);
std::vector<OsimCoordinateTask> load_osim_coordinate_tasks(const std::string& path);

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

/// The model in its own coordinates on osim_to_scene's skeleton: one coordinate per OpenSim
/// coordinate (named as in the file; ranges, clamped and locked flags, couplers), each joint's
/// axes with their functions. Throws InputError (file, the XML line) for a coordinate named
/// twice, a range with min > max, a coupler naming an unknown coordinate, coupling one twice,
/// or couplers that form a cycle.
CoordinateModel osim_coordinate_model(const OsimModel& model, const Skeleton& skeleton, const std::string& file);

struct StorageTable;
/// A motion in the model's coordinates (a .mot: time and one column per coordinate, rotations
/// in degrees when the table says inDegrees=yes, else radians; translations in metres) as a
/// clip on osim_to_scene's skeleton: a LINEAR translation and rotation track per joint, keyed at
/// the table's times. Throws InputError (motion_file) when a column is not one of the model's
/// coordinates or a free coordinate has no column (both listed), or times do not increase.
Clip osim_motion_clip(const OsimModel& model, const Skeleton& skeleton, const StorageTable& motion,
                      const std::string& motion_file, const std::string& model_file);

}  // namespace animkit
