#include "fk_all.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "hexapose/io/csv.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/kinematics/assembly_modes.hpp"

namespace hexapose::apps {
namespace {

StrutLengths parseLengths(const std::string& text) {
  StrutLengths l;
  size_t begin = 0;
  int k = 0;
  while (true) {
    const size_t end = std::min(text.find(',', begin), text.size());
    if (k == 6) throw io::InputError("--lengths: expected six lengths l1,...,l6 [m], got more in '" + text + "'");
    double v = 0.0;
    const char* first = text.data() + begin;
    const char* last = text.data() + end;
    while (first < last && *first == ' ') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || ptr != last || !std::isfinite(v) || !(v > 0.0)) {
      throw io::InputError("--lengths: length " + std::to_string(k + 1) + " '" + text.substr(begin, end - begin) +
                           "' is not a positive number [m]");
    }
    l[k++] = v;
    if (end == text.size()) break;
    begin = end + 1;
  }
  if (k != 6) throw io::InputError("--lengths: expected six lengths l1,...,l6 [m], got " + std::to_string(k));
  return l;
}

}  // namespace

int runFkAll(const std::string& geometry_path, const std::string& lengths_text, const std::string& out_path) {
  const Geometry geometry = io::loadGeometry(geometry_path);
  const StrutLengths lengths = parseLengths(lengths_text);
  const AssemblyModeOptions options;
  const auto t0 = std::chrono::steady_clock::now();
  const AssemblyModes result = allAssemblyModes(geometry, lengths, options);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  char summary[256];
  std::snprintf(summary, sizeof summary,
                "%zu assembly modes in %.1f ms: %d Newton starts from %d sampled attitudes, %d converged, last new "
                "mode at start %d",
                result.modes.size(), ms, result.starts, options.starts, result.converged_starts,
                result.last_new_start + 1);
  io::CsvWriter out(
      out_path,
      {"mode", "x", "y", "z", "qw", "qx", "qy", "qz", "roll_deg", "pitch_deg", "yaw_deg", "status", "residual", "rcond",
       "singular_value_ratio"},
      {"hexapose fk --all, geometry " + geometry.name + "; pose of p in b (m, unit quaternion q_b_p)", summary,
       "residual: max |l_k - l| [m]; rcond: 1-norm reciprocal condition of the FK Jacobian; "
       "singular_value_ratio: sigma_min/sigma_max, rotation columns scaled by the platform radius"});
  constexpr double deg = 180.0 / std::numbers::pi;
  for (size_t i = 0; i < result.modes.size(); ++i) {
    const AssemblyMode& m = result.modes[i];
    const Eigen::Quaterniond q = m.T_b_p.quaternion();
    const Vec3 rpy = rpyFromRotation(m.T_b_p.R) * deg;
    out << static_cast<double>(i + 1) << m.T_b_p.p.x() << m.T_b_p.p.y() << m.T_b_p.p.z() << q.w() << q.x() << q.y()
        << q.z() << rpy.x() << rpy.y() << rpy.z();
    out.text(toString(m.status)) << m.residual << m.rcond << m.singular_value_ratio;
    out.endRow();
  }
  out.close();
  if (result.modes.empty()) {
    std::fprintf(stderr, "hexapose fk --all: no pose of %s reaches these lengths (%d starts)\n", geometry.name.c_str(),
                 result.starts);
    return 1;
  }
  return 0;
}

}  // namespace hexapose::apps
