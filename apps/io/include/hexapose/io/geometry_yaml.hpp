#pragma once
/// Hexapod geometry YAML (conventions.md, "YAML config"). Required keys: name,
/// base_joints, platform_joints, strut_length {min, max}, home_pose {position, rpy_deg};
/// optional: description, imu {position, rpy_deg}, tcp {position}, site {latitude_deg,
/// height_m, g}, base {rpy_deg}. Unknown keys are an error naming the key and the file.
#include <string>

#include "hexapose/io/yaml.hpp"
#include "hexapose/kinematics/geometry.hpp"

namespace hexapose::io {

/// Loads and validates (hexapose::isValid) a geometry; throws InputError naming the file,
/// line and key of the first problem.
Geometry loadGeometry(const std::string& path);
/// The same from an already parsed document (for geometries embedded in other files).
Geometry parseGeometry(const YamlView& root);

/// Parses "x,y,z,qw,qx,qy,qz" (m, unit quaternion q_b_p) as given on a command line;
/// `what` names the flag in the error.
Pose parsePoseText(const std::string& text, const std::string& what);

}  // namespace hexapose::io
