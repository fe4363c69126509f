#include "hexapose/io/geometry_yaml.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

#include "hexapose/io/errors.hpp"

namespace hexapose::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Joints parseJoints(const YamlView& list) {
  if (!list.isSequence()) list.fail("expected a list of six [x, y, z] rows in metres");
  if (list.size() != 6) list.fail("expected exactly 6 joints, found " + std::to_string(list.size()));
  Joints joints;
  for (size_t k = 0; k < 6; ++k) joints.col(static_cast<int>(k)) = list.at(k).asVec3();
  return joints;
}

Pose parsePoseRpy(const YamlView& node, bool position_required) {
  node.allowKeys({"position", "rpy_deg"});
  Vec3 position = Vec3::Zero();
  if (position_required || node.has("position")) position = node["position"].asVec3();
  const Vec3 rpy_deg = node.has("rpy_deg") ? node["rpy_deg"].asVec3() : Vec3::Zero();
  return Pose::fromRpy(rpy_deg * kDeg, position);
}

}  // namespace

Geometry parseGeometry(const YamlView& root) {
  root.allowKeys({"name", "description", "base_joints", "platform_joints", "strut_length", "home_pose", "imu", "tcp",
                  "site", "base"});
  Geometry g;
  g.name = root["name"].asString();
  g.B_b = parseJoints(root["base_joints"]);
  g.P_p = parseJoints(root["platform_joints"]);
  const YamlView stroke = root["strut_length"];
  stroke.allowKeys({"min", "max"});
  g.strut_min = stroke["min"].asDouble();
  g.strut_max = stroke["max"].asDouble();
  if (!(g.strut_min > 0.0 && g.strut_min < g.strut_max)) {
    stroke.fail("needs 0 < min < max [m], got min " + std::to_string(g.strut_min) + ", max " +
                std::to_string(g.strut_max));
  }
  g.T_b_p_home = parsePoseRpy(root["home_pose"], true);
  if (auto imu = root.optional("imu")) g.T_p_i = parsePoseRpy(*imu, true);
  if (auto tcp = root.optional("tcp")) {
    tcp->allowKeys({"position"});
    g.p_p_tcp = (*tcp)["position"].asVec3();
  }
  if (auto site = root.optional("site")) {
    site->allowKeys({"latitude_deg", "height_m", "g"});
    const double lat_deg = (*site)["latitude_deg"].asDouble();
    if (std::abs(lat_deg) > 90.0) (*site)["latitude_deg"].fail("latitude must be within [-90, 90] degrees");
    g.site.latitude_rad = lat_deg * kDeg;
    g.site.height_m = site->getDouble("height_m", 0.0);
    if (site->has("g")) {
      const double gravity = (*site)["g"].asDouble();
      if (!(gravity > 0.0)) (*site)["g"].fail("gravity must be > 0 m/s^2");
      g.site.gravity = gravity;
    }
  }
  if (auto base = root.optional("base")) {
    base->allowKeys({"rpy_deg"});
    g.R_level_b = rotationFromRpy((*base)["rpy_deg"].asVec3() * kDeg);
  }
  std::string why;
  if (!isValid(g, &why)) root.fail("invalid geometry: " + why);
  return g;
}

Geometry loadGeometry(const std::string& path) { return parseGeometry(YamlView::loadFile(path)); }

Pose parsePoseText(const std::string& text, const std::string& what) {
  double v[7];
  size_t start = 0;
  for (int i = 0; i < 7; ++i) {
    const size_t comma = text.find(',', start);
    if ((i < 6) != (comma != std::string::npos)) {
      throw InputError(what + ": expected 7 comma-separated numbers x,y,z,qw,qx,qy,qz (m, unit quaternion), got '" +
                       text + "'");
    }
    const std::string cell = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v[i]);
    if (ec != std::errc() || ptr != cell.data() + cell.size() || !std::isfinite(v[i])) {
      throw InputError(what + ": '" + cell + "' is not a finite number");
    }
    start = comma + 1;
  }
  const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
  if (std::abs(q.norm() - 1.0) > 1e-6) {
    throw InputError(what + ": quaternion norm is " + std::to_string(q.norm()) + ", expected 1 (within 1e-6)");
  }
  return Pose::fromQuaternion(q, Vec3(v[0], v[1], v[2]));
}

}  // namespace hexapose::io
