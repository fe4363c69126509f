// hexapose excitation: design the commissioning excitation (issue 9) for a geometry and write
// it as a scenario-style `moves` list (config/scenarios/commissioning.yaml holds one).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <numbers>

#include "cli_checks.hpp"
#include "common.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/sim/excitation.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct ExcitationCliOptions {
  std::string geometry = configPath("hexapods/machine-tool.yaml");
  double duration = 0.0;
  std::string out;
  std::vector<double> levels = {1.0, 3.0, 6.0};
  double translation_amplitude = 0.03;
  double rotation_amplitude_deg = 3.0;
  double v_max = 0.2, j_max = 100.0, rest = 1.5, dwell = 0.15;
  double strut_speed_max = 0.3, strut_acceleration_max = 20.0;
  int min_reversals = 4;
};

int runExcitation(const ExcitationCliOptions& o) {
  const Geometry geometry = io::loadGeometry(o.geometry);
  sim::ExcitationOptions e;
  e.duration = o.duration;
  e.acceleration_levels = o.levels;
  e.translation_amplitude = o.translation_amplitude;
  e.rotation_amplitude = o.rotation_amplitude_deg * kDeg;
  e.v_max = o.v_max;
  e.j_max = o.j_max;
  e.rest = o.rest;
  e.dwell = o.dwell;
  e.strut_speed_max = o.strut_speed_max;
  e.strut_acceleration_max = o.strut_acceleration_max;
  e.min_reversals = o.min_reversals;
  const sim::ExcitationResult r = sim::designExcitation(geometry, e);
  if (!r.ok()) {
    throw io::InputError(o.geometry + ", --duration " + std::to_string(o.duration) + " s: " + sim::toString(r.status) +
                         ": " + r.why);
  }
  std::FILE* f = o.out == "-" ? stdout : std::fopen(o.out.c_str(), "w");
  if (f == nullptr) throw io::InputError(o.out + ": cannot write: " + std::strerror(errno));
  const sim::ExcitationStats& st = r.stats;
  std::fprintf(f, "# hexapose excitation --geometry %s --duration %g: %zu moves in %d blocks, levels",
               o.geometry.c_str(), o.duration, r.moves.size(), st.blocks);
  for (double a : o.levels) std::fprintf(f, " %g", a);
  std::fprintf(f, " m/s^2, %d rests >= %g s\n# strut reversals", st.rests, o.rest);
  for (int k : st.strut_reversals) std::fprintf(f, " %d", k);
  std::fprintf(f, "; struts within [%.4f, %.4f] m, peak %.3f m/s, %.2f m/s^2\n", st.min_strut_length,
               st.max_strut_length, st.peak_strut_speed, st.peak_strut_acceleration);
  std::fprintf(f, "# TCP poses in b (m, deg), from and back to the home pose; paste under a hexapod scenario\n");
  std::fprintf(f, "moves:\n");
  for (const sim::TcpMove& m : r.moves) {
    std::fprintf(f, "  - position_m: [%.9f, %.9f, %.9f]\n", m.position.x(), m.position.y(), m.position.z());
    std::fprintf(f, "    rpy_deg: [%.9f, %.9f, %.9f]\n", m.rpy.x() / kDeg, m.rpy.y() / kDeg, m.rpy.z() / kDeg);
    if (m.profile.shape == sim::ProfileShape::JerkLimited) {
      std::fprintf(f, "    profile: {shape: %s, v_max: %g, a_max: %g, j_max: %g}\n", toString(m.profile.shape),
                   m.profile.v_max, m.profile.a_max, m.profile.j_max);
    } else {
      std::fprintf(f, "    profile: {shape: %s, duration_s: %.9f}\n", toString(m.profile.shape), m.profile.duration);
    }
    std::fprintf(f, "    dwell_s: %.9f\n", m.dwell);
  }
  if (f != stdout && std::fclose(f) != 0) throw io::InputError(o.out + ": write failed");
  if (o.out != "-") {
    std::printf("hexapose excitation: %zu moves, %d blocks, %d rests, strut reversals min %d -> %s\n", r.moves.size(),
                st.blocks, st.rests, *std::min_element(st.strut_reversals.begin(), st.strut_reversals.end()),
                o.out.c_str());
  }
  return 0;
}

Runner setup(CLI::App& sub) {
  auto o = std::make_shared<ExcitationCliOptions>();
  sub.add_option("--geometry", o->geometry, "hexapod geometry YAML")->capture_default_str();
  // Each number is checked here, so that a bad one is named by its flag (sim::ExcitationOptions::
  // isValid names its fields, and an infinite speed or jerk limit failed a precondition: abort).
  sub.add_option("--duration", o->duration, "total duration of the moves and dwells [s]")
      ->required()
      ->check(finiteBound(0.0, true, "a duration [s]"));
  sub.add_option("--out", o->out, "moves YAML to write ('-' is stdout)")->required();
  sub.add_option("--levels", o->levels, "TCP acceleration levels [m/s^2], one block each")
      ->capture_default_str()
      ->check(finiteBound(0.0, true, "an acceleration [m/s^2]"));  // each level
  sub.add_option("--translation-amplitude", o->translation_amplitude, "doublet amplitude along x, y, z [m]")
      ->capture_default_str()
      ->check(finiteBound(0.0, true, "an amplitude [m]"));
  sub.add_option("--rotation-amplitude-deg", o->rotation_amplitude_deg, "doublet amplitude about each axis [deg]")
      ->capture_default_str()
      ->check(finiteRange(0.0, true, 0.5 / kDeg, "an angle [deg]"));  // below 0.5 rad: ExcitationOptions::isValid
  sub.add_option("--v-max", o->v_max, "TCP speed limit [m/s]")
      ->capture_default_str()
      ->check(finiteBound(0.0, true, "a speed [m/s]"));
  sub.add_option("--j-max", o->j_max, "TCP jerk limit [m/s^3]")
      ->capture_default_str()
      ->check(finiteBound(0.0, true, "a jerk [m/s^3]"));
  sub.add_option("--rest", o->rest, "rest at home after each block [s]")
      ->capture_default_str()
      ->check(finiteBound(0.0, true, "a duration [s]"));
  sub.add_option("--dwell", o->dwell, "pause after each stroke [s]")
      ->capture_default_str()
      ->check(finiteBound(0.0, false, "a duration [s]"));  // 0: no pause
  sub.add_option("--strut-speed-max", o->strut_speed_max, "actuator speed limit [m/s]")
      ->capture_default_str()
      ->check(finiteBound(0.0, true, "a speed [m/s]"));
  sub.add_option("--strut-acceleration-max", o->strut_acceleration_max, "actuator acceleration limit [m/s^2]")
      ->capture_default_str()
      ->check(finiteBound(0.0, true, "an acceleration [m/s^2]"));
  sub.add_option("--min-reversals", o->min_reversals, "reversals every strut needs")
      ->capture_default_str()
      ->check(bound(0.0, false, "an integer"));  // 0: no requirement
  return [o] { return runExcitation(*o); };
}

const bool registered = registerSubcommand(
    {"excitation",
     "Design a commissioning excitation (six-axis doublets at several acceleration levels, rests) -> moves YAML",
     setup});

}  // namespace
}  // namespace hexapose::apps
