#include "hexapose/io/scenario_yaml.hpp"

#include <filesystem>
#include <numbers>

#include "hexapose/core/ensure.hpp"
#include "hexapose/imu/gravity.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"

namespace hexapose::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string resolve(const std::string& scenario_path, const YamlView& key) {
  const std::filesystem::path p(key.asString());
  if (p.is_absolute()) return p.string();
  const std::filesystem::path resolved = std::filesystem::path(scenario_path).parent_path() / p;
  std::error_code ec;  // a name the file system refuses (too long, a loop) is an error too
  if (!std::filesystem::exists(resolved, ec)) {
    key.fail("file '" + resolved.string() + (ec ? "' cannot be looked up: " + ec.message() : "' does not exist"));
  }
  return resolved.lexically_normal().string();
}

double positive(const YamlView& map, const std::string& key, double fallback) {
  if (!map.has(key)) return fallback;
  const double v = map[key].asDouble();
  if (!(v > 0.0)) map[key].fail("must be > 0");
  return v;
}

double nonNegative(const YamlView& map, const std::string& key, double fallback) {
  if (!map.has(key)) return fallback;
  const double v = map[key].asDouble();
  if (!(v >= 0.0)) map[key].fail("must be >= 0");
  return v;
}

sim::ProfileSpec parseProfile(const YamlView& v) {
  v.allowKeys({"shape", "duration_s", "v_max", "a_max", "j_max"});
  sim::ProfileSpec p;
  p.shape = v.getEnum("shape", sim::ProfileShape::JerkLimited);
  p.duration = positive(v, "duration_s", p.duration);
  p.v_max = positive(v, "v_max", p.v_max);
  p.a_max = positive(v, "a_max", p.a_max);
  p.j_max = positive(v, "j_max", p.j_max);
  return p;
}

sim::EncoderModel parseEncoder(const YamlView& v) {
  v.allowKeys({"resolution_m", "backlash_m"});
  sim::EncoderModel e;
  e.resolution = nonNegative(v, "resolution_m", e.resolution);
  e.backlash = nonNegative(v, "backlash_m", e.backlash);
  return e;
}

sim::IntegratorOptions parseIntegrator(const YamlView& v) {
  v.allowKeys({"method", "relative_tolerance", "absolute_tolerance", "max_step_s"});
  sim::IntegratorOptions o;
  o.method = v.getEnum("method", sim::IntegratorMethod::Bdf);
  o.relative_tolerance = positive(v, "relative_tolerance", o.relative_tolerance);
  o.absolute_tolerance = positive(v, "absolute_tolerance", o.absolute_tolerance);
  o.max_step = nonNegative(v, "max_step_s", o.max_step);
  std::string why;
  if (!o.isValid(&why)) v.fail(why);
  return o;
}

void parseZeroInput(const YamlView& v, double* duration, double* rate) {
  v.allowKeys({"duration_s", "rate_hz"});
  *duration = nonNegative(v, "duration_s", *duration);
  *rate = positive(v, "rate_hz", *rate);
}

// The keys both kinds of scenario share: encoder, power-on clock, zero-input record, integrator.
template <class Scenario>
void parseRunKeys(const YamlView& root, Scenario* s) {
  if (auto e = root.optional("encoder")) s->encoder = parseEncoder(*e);
  s->power_on_time = nonNegative(root, "power_on_s", s->power_on_time);
  s->run_interval = nonNegative(root, "run_interval_s", s->run_interval);
  if (auto z = root.optional("zero_input")) parseZeroInput(*z, &s->zero_input_duration, &s->zero_input_rate_hz);
  if (auto i = root.optional("integrator")) s->integrator = parseIntegrator(*i);
}

void checkRate(const YamlView& root, double rate, const imu::SensorModel& m, const std::string& what) {
  if (m.band_limit_hz > 0.0 && rate < 2.0 * m.band_limit_hz) {
    const YamlView key = root.has("sample_rate_hz") ? root["sample_rate_hz"] : root;
    key.fail("sample rate " + std::to_string(rate) + " Hz is below twice the " + what + " band limit " +
             std::to_string(m.band_limit_hz) + " Hz");
  }
}

sim::StrutBedScenario parseStrutBed(const YamlView& root, const SensorConfig& sensor) {
  root.allowKeys({"name", "kind", "description", "runs", "seed", "sensor", "sample_rate_hz", "site", "rest_before_s",
                  "rest_after_s", "move", "stroke_m", "carriage", "vibration", "encoder", "power_on_s",
                  "run_interval_s", "zero_input", "integrator"});
  sim::StrutBedScenario s;
  s.name = root["name"].asString();
  if (sensor.six_axis) root["sensor"].fail("the strut test bed needs a single-axis-accelerometer sensor");
  s.accelerometer = sensor.accelerometer;
  s.sample_rate_hz = positive(root, "sample_rate_hz", s.sample_rate_hz);
  checkRate(root, s.sample_rate_hz, s.accelerometer, "accelerometer's");
  if (auto site = root.optional("site")) {
    site->allowKeys({"latitude_deg", "height_m", "g"});
    if (site->has("g")) {
      s.gravity = positive(*site, "g", 9.81);
    } else {
      const double lat = (*site)["latitude_deg"].asDouble();
      if (std::abs(lat) > 90.0) (*site)["latitude_deg"].fail("latitude must be within [-90, 90] degrees");
      s.gravity = imu::normalGravity(lat * kDeg, site->getDouble("height_m", 0.0));
    }
  }
  s.rest_before = nonNegative(root, "rest_before_s", s.rest_before);
  s.rest_after = nonNegative(root, "rest_after_s", s.rest_after);
  if (auto stroke = root.optional("stroke_m")) {
    stroke->allowKeys({"min", "max"});
    s.stroke_min = (*stroke)["min"].asDouble();
    s.stroke_max = (*stroke)["max"].asDouble();
    if (!(s.stroke_min < s.stroke_max)) stroke->fail("needs min < max [m]");
  }
  const YamlView move = root["move"];
  move.allowKeys({"distance_m", "start_m", "profile"});
  s.distance = nonNegative(move, "distance_m", s.distance);
  s.start_position = move.getDouble("start_m", s.start_position);
  if (auto p = move.optional("profile")) s.profile = parseProfile(*p);
  if (s.start_position < s.stroke_min || s.start_position + s.distance > s.stroke_max) {
    move.fail("the move from " + std::to_string(s.start_position) + " m by " + std::to_string(s.distance) +
              " m leaves the stroke [" + std::to_string(s.stroke_min) + ", " + std::to_string(s.stroke_max) + "] m");
  }
  if (auto c = root.optional("carriage")) {
    c->allowKeys({"mass_kg", "mode_hz", "damping_ratio", "servo_bandwidth_hz"});
    s.carriage_mass = positive(*c, "mass_kg", s.carriage_mass);
    s.mode_hz = positive(*c, "mode_hz", s.mode_hz);
    s.damping_ratio = nonNegative(*c, "damping_ratio", s.damping_ratio);
    s.servo_bandwidth_hz = positive(*c, "servo_bandwidth_hz", s.servo_bandwidth_hz);
  }
  if (auto vib = root.optional("vibration")) {
    for (size_t i = 0; i < vib->size(); ++i) {
      const YamlView v = vib->at(i);
      v.allowKeys({"frequency_hz", "amplitude_m_s2"});
      s.vibration.push_back({positive(v, "frequency_hz", 0.0), nonNegative(v, "amplitude_m_s2", 0.0)});
      if (s.vibration.back().frequency_hz * 2.0 > s.sample_rate_hz) {
        v["frequency_hz"].fail("vibration above the Nyquist frequency of the sample rate");
      }
    }
  }
  parseRunKeys(root, &s);
  std::string why;
  if (!s.isValid(&why)) root.fail("invalid scenario: " + why);
  return s;
}

Vec6 vec6(const YamlView& v) {
  const std::vector<double> d = v.asDoubles(6);
  Vec6 out;
  for (int k = 0; k < 6; ++k) out[k] = d[k];
  return out;
}

Vec6 factors(const YamlView& map, const std::string& key, double min_value) {
  if (!map.has(key)) return Vec6::Ones();
  const Vec6 f = vec6(map[key]);
  if (!(f.array() >= min_value).all() || !(f.array() <= 1.0 / min_value).all()) {
    map[key].fail("factors must lie within [" + std::to_string(min_value) + ", " + std::to_string(1.0 / min_value) +
                  "] of the nominal");
  }
  return f;
}

/// The shared plant file (config/machines/*.yaml, kind: hexapod-machine): `nominal:` sets
/// the scenario's nominal machine, `as_built:` its truth (docs/formats.md, section 15).
void parsePlant(const YamlView& root, sim::HexapodScenario* s) {
  root.allowKeys({"name", "kind", "description", "geometry", "nominal", "as_built"});
  const std::string kind = root["kind"].asString();
  if (kind != "hexapod-machine") root["kind"].fail("expected 'hexapod-machine', got '" + kind + "'");
  const YamlView n = root["nominal"];
  n.allowKeys(
      {"mass_kg", "inertia_kg_m2", "mode_hz", "damping_ratio", "servo_bandwidth_hz", "encoder", "sag_feed_forward"});
  s->platform_mass = n["mass_kg"].asDouble();
  if (!(s->platform_mass > 0.0)) n["mass_kg"].fail("must be > 0");
  s->platform_inertia = n["inertia_kg_m2"].asVec3();
  if (!(s->platform_inertia.array() > 0.0).all()) n["inertia_kg_m2"].fail("principal moments must be > 0");
  s->mode_hz = n["mode_hz"].asDouble();
  if (!(s->mode_hz > 0.0)) n["mode_hz"].fail("must be > 0");
  s->damping_ratio = n["damping_ratio"].asDouble();
  if (!(s->damping_ratio >= 0.0 && s->damping_ratio < 1.0)) n["damping_ratio"].fail("must be within [0, 1)");
  s->servo_bandwidth_hz = positive(n, "servo_bandwidth_hz", s->servo_bandwidth_hz);
  s->encoder = parseEncoder(n["encoder"]);
  if (auto sag = n.optional("sag_feed_forward")) {
    sag->allowKeys({"enabled", "mass_kg", "stiffness_n_per_m"});
    s->gravity_compensation = sag->getBool("enabled", true);
    s->sag_mass = positive(*sag, "mass_kg", 0.0);
    s->sag_stiffness = positive(*sag, "stiffness_n_per_m", 0.0);
  }
  const YamlView a = root["as_built"];
  a.allowKeys({"mass_kg", "inertia_kg_m2", "p_p_cg_m", "strut_stiffness_factors", "strut_damping_factors", "backlash_m",
               "imu_mount_rotation_rad", "imu_lever_arm_error_m", "imu_time_offset_s"});
  sim::HexapodAsBuilt& b = s->as_built;
  b.platform_mass = positive(a, "mass_kg", 0.0);
  if (a.has("inertia_kg_m2")) {
    b.platform_inertia = a["inertia_kg_m2"].asVec3();
    if (!(b.platform_inertia.array() > 0.0).all()) a["inertia_kg_m2"].fail("principal moments must be > 0");
  }
  if (a.has("p_p_cg_m")) {
    b.p_p_cg = a["p_p_cg_m"].asVec3();
    if (b.p_p_cg.norm() > 0.5) a["p_p_cg_m"].fail("the centre of mass must lie within 0.5 m of the platform origin");
  }
  b.stiffness_factor = factors(a, "strut_stiffness_factors", 0.5);
  b.damping_factor = factors(a, "strut_damping_factors", 0.2);
  if (a.has("backlash_m")) {
    b.backlash = vec6(a["backlash_m"]);
    if (!(b.backlash->array() >= 0.0).all()) a["backlash_m"].fail("per-strut backlash must be >= 0 m");
  }
  if (a.has("imu_mount_rotation_rad")) {
    b.imu_mount_rotation = a["imu_mount_rotation_rad"].asVec3();
    if (b.imu_mount_rotation.norm() > 0.1) a["imu_mount_rotation_rad"].fail("must be below 0.1 rad");
  }
  if (a.has("imu_lever_arm_error_m")) {
    b.imu_lever_arm_error = a["imu_lever_arm_error_m"].asVec3();
    if (b.imu_lever_arm_error.norm() > 0.1) a["imu_lever_arm_error_m"].fail("must be below 0.1 m");
  }
  b.imu_time_offset = nonNegative(a, "imu_time_offset_s", 0.0);
  std::string why;
  if (!b.isValid(&why)) a.fail(why);
}

sim::HexapodScenario parseHexapod(const YamlView& root, const SensorConfig& sensor, const Geometry& geometry,
                                  const std::optional<YamlView>& plant) {
  root.allowKeys({"name", "kind", "description", "runs", "seed", "sensor", "geometry", "plant", "sample_rate_hz",
                  "rest_before_s", "moves", "platform", "encoder", "power_on_s", "run_interval_s", "zero_input",
                  "integrator", "tool_force"});
  sim::HexapodScenario s;
  s.name = root["name"].asString();
  s.geometry = geometry;
  if (!sensor.six_axis) root["sensor"].fail("the hexapod scenario needs a six-axis-imu sensor");
  s.imu = sensor.imu;
  s.sample_rate_hz = positive(root, "sample_rate_hz", s.sample_rate_hz);
  checkRate(root, s.sample_rate_hz, s.imu.accelerometer, "accelerometer's");
  checkRate(root, s.sample_rate_hz, s.imu.gyroscope, "gyroscope's");
  s.rest_before = nonNegative(root, "rest_before_s", s.rest_before);
  Pose previous = geometry.T_b_p_home * Pose{Mat3::Identity(), geometry.p_p_tcp};
  if (auto moves = root.optional("moves")) {
    for (size_t i = 0; i < moves->size(); ++i) {
      const YamlView v = moves->at(i);
      v.allowKeys({"position_m", "offset_m", "rpy_deg", "profile", "dwell_s", "circle"});
      sim::TcpMove m;
      if (auto c = v.optional("circle")) {
        for (const char* key : {"position_m", "offset_m", "rpy_deg", "profile"}) {
          if (v.has(key)) v[key].fail("a circle move starts where the previous move ended: no target or profile");
        }
        if (i + 1 != moves->size()) v.fail("a circle never stops, so it must be the last move");
        c->allowKeys(
            {"radius_m", "speed_m_s", "duration_s", "ramp_s", "tilt_amplitude_deg", "tilt_frequency_hz", "tilt_axis"});
        m.kind = sim::MoveKind::Circle;
        m.circle.radius = (*c)["radius_m"].asDouble();
        if (!(m.circle.radius > 0.0)) (*c)["radius_m"].fail("must be > 0");
        m.circle.speed = (*c)["speed_m_s"].asDouble();
        if (!(m.circle.speed > 0.0)) (*c)["speed_m_s"].fail("must be > 0");
        m.circle.duration = (*c)["duration_s"].asDouble();
        if (!(m.circle.duration > 0.0)) (*c)["duration_s"].fail("must be > 0");
        m.circle.ramp = nonNegative(*c, "ramp_s", m.circle.ramp);
        if (m.circle.ramp > m.circle.duration) (*c)["ramp_s"].fail("must not exceed duration_s");
        m.circle.tilt_amplitude = nonNegative(*c, "tilt_amplitude_deg", 0.0) * kDeg;
        if (m.circle.tilt_amplitude >= 0.5) (*c)["tilt_amplitude_deg"].fail("must be below 28 degrees");
        m.circle.tilt_frequency = nonNegative(*c, "tilt_frequency_hz", 0.0);
        if (c->has("tilt_axis")) {
          m.circle.tilt_axis = (*c)["tilt_axis"].asVec3();
          if (m.circle.tilt_axis.norm() < 1e-9) (*c)["tilt_axis"].fail("must be a non-zero vector");
        }
        m.dwell = 0.0;
        if (v.has("dwell_s") && v["dwell_s"].asDouble() != 0.0) v["dwell_s"].fail("a circle never stops: dwell 0");
        s.moves.push_back(m);
        continue;
      }
      if (v.has("position_m") == v.has("offset_m")) v.fail("give exactly one of position_m (TCP in b) or offset_m");
      m.position = v.has("position_m") ? v["position_m"].asVec3() : Vec3(previous.p + v["offset_m"].asVec3());
      m.rpy = v.has("rpy_deg") ? Vec3(v["rpy_deg"].asVec3() * kDeg) : rpyFromRotation(previous.R);
      if (auto p = v.optional("profile")) m.profile = parseProfile(*p);
      m.dwell = nonNegative(v, "dwell_s", 1.0);
      previous = {rotationFromRpy(m.rpy), m.position};
      s.moves.push_back(m);
    }
  }
  if (plant) {
    for (const char* key : {"platform", "encoder", "geometry"}) {
      if (root.has(key)) {
        root[key].fail(std::string("give either `plant:` (the shared machine file, which holds the ") + key + ") or `" +
                       key + ":`, not both");
      }
    }
    parsePlant(*plant, &s);
  }
  if (auto p = root.optional("platform")) {
    p->allowKeys(
        {"mass_kg", "inertia_kg_m2", "mode_hz", "damping_ratio", "servo_bandwidth_hz", "gravity_compensation"});
    s.platform_mass = positive(*p, "mass_kg", s.platform_mass);
    if (p->has("inertia_kg_m2")) {
      s.platform_inertia = (*p)["inertia_kg_m2"].asVec3();
      if (!(s.platform_inertia.array() > 0.0).all()) (*p)["inertia_kg_m2"].fail("principal moments must be > 0");
    }
    s.mode_hz = positive(*p, "mode_hz", s.mode_hz);
    s.damping_ratio = nonNegative(*p, "damping_ratio", s.damping_ratio);
    s.servo_bandwidth_hz = positive(*p, "servo_bandwidth_hz", s.servo_bandwidth_hz);
    s.gravity_compensation = p->getBool("gravity_compensation", s.gravity_compensation);
  }
  if (auto force = root.optional("tool_force")) {
    for (size_t i = 0; i < force->size(); ++i) {
      const YamlView v = force->at(i);
      v.allowKeys({"frequency_hz", "force_n"});
      sim::ToolForceLine line{positive(v, "frequency_hz", 0.0), v["force_n"].asVec3()};
      if (2.0 * line.frequency_hz >= s.sample_rate_hz) v["frequency_hz"].fail("at or above the Nyquist frequency");
      if (!line.force_b.allFinite()) v["force_n"].fail("must be finite");
      s.tool_force.push_back(line);
    }
  }
  parseRunKeys(root, &s);
  std::string why;
  if (!s.isValid(&why)) {
    YamlView at = (why.find("stroke") != std::string::npos && root.has("moves")) ? root["moves"] : root;
    if (plant && why.find("as_built") != std::string::npos) at = (*plant)["as_built"];
    at.fail("invalid scenario: " + why);
  }
  return s;
}

}  // namespace

void replaceSensor(ScenarioConfig* config, const std::string& sensor_path) {
  HEXAPOSE_ENSURE(config->hexapod.has_value(), "replaceSensor: not a hexapod scenario");
  sim::HexapodScenario& s = *config->hexapod;
  s.imu = loadSixAxisImu(sensor_path);
  std::string why;
  if (!s.isValid(&why)) throw InputError(sensor_path + ": " + why);
  config->sensor_path = sensor_path;
}

ScenarioConfig loadScenario(const std::string& path) {
  const YamlView root = YamlView::loadFile(path);
  if (!root.isMap()) root.fail("expected a map");
  ScenarioConfig c;
  c.path = path;
  c.name = root["name"].asString();
  if (root.has("runs")) {
    const long runs = root["runs"].asInt();
    if (runs < 1 || runs > 10000) root["runs"].fail("expected 1..10000 runs");
    c.runs = static_cast<int>(runs);
  }
  if (root.has("seed")) {
    const long seed = root["seed"].asInt();
    if (seed < 0) root["seed"].fail("expected a seed >= 0");
    c.seed = static_cast<uint64_t>(seed);
  }
  const std::string kind = root["kind"].asString();
  c.sensor_path = resolve(path, root["sensor"]);
  const SensorConfig sensor = loadSensor(c.sensor_path);
  if (kind == "strut-test-bed") {
    c.strut_bed = parseStrutBed(root, sensor);
  } else if (kind == "hexapod") {
    std::optional<YamlView> plant;
    if (root.has("plant")) {
      c.plant_path = resolve(path, root["plant"]);
      plant = YamlView::loadFile(c.plant_path);
      if (!plant->isMap()) plant->fail("expected a map");
      c.geometry_path = resolve(c.plant_path, (*plant)["geometry"]);
    } else {
      c.geometry_path = resolve(path, root["geometry"]);
    }
    c.hexapod = parseHexapod(root, sensor, loadGeometry(c.geometry_path), plant);
  } else {
    root["kind"].fail("expected 'strut-test-bed' or 'hexapod', got '" + kind + "'");
  }
  return c;
}

}  // namespace hexapose::io
