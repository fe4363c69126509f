// The C API over hexapose::kinematics, hexapose::fusion and the io readers. Every entry
// point catches everything: no exception crosses into C. The wrapper is thin on purpose:
// options start from the C++ defaults and only the fields the C struct names are set, so
// the library's own additions keep their defaults here.
#include "hexapose/c_api.h"

#include <sys/stat.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"

struct hexapose_geometry {
  hexapose::Geometry geometry;
};

struct hexapose_corrector {
  hexapose_corrector(const hexapose::Geometry& g, const hexapose::fusion::CorrectorOptions& o)
      : geometry(g), corrector(g, o) {}
  hexapose::Geometry geometry;
  hexapose::fusion::PoseCorrector corrector;
  hexapose::fusion::CorrectorOutput output;  ///< kept here so step() needs no stack copy
};

namespace {

thread_local char g_message[1024] = "";

hexapose_status fail(hexapose_status status, const char* what) {
  std::snprintf(g_message, sizeof g_message, "%s", what);
  return status;
}

/// Runs `body` (returning hexapose_status) and turns any exception into a status + message.
template <typename F>
hexapose_status guarded(const char* function, F&& body) {
  try {
    return body();
  } catch (const hexapose::io::InputError& e) {
    return fail(HEXAPOSE_ERROR_INPUT, e.what());
  } catch (const std::bad_alloc&) {
    return fail(HEXAPOSE_ERROR_INTERNAL, (std::string(function) + ": out of memory").c_str());
  } catch (const std::exception& e) {
    return fail(HEXAPOSE_ERROR_INTERNAL, (std::string(function) + ": " + e.what()).c_str());
  } catch (...) {
    return fail(HEXAPOSE_ERROR_INTERNAL, (std::string(function) + ": unknown exception").c_str());
  }
}

hexapose::Pose poseFrom(const double pose[7]) {
  return hexapose::Pose::fromQuaternion(Eigen::Quaterniond(pose[3], pose[4], pose[5], pose[6]),
                                        hexapose::Vec3(pose[0], pose[1], pose[2]));
}

void poseTo(const hexapose::Pose& T, double pose[7]) {
  const Eigen::Quaterniond q = T.quaternion();
  pose[0] = T.p.x();
  pose[1] = T.p.y();
  pose[2] = T.p.z();
  pose[3] = q.w();
  pose[4] = q.x();
  pose[5] = q.y();
  pose[6] = q.z();
}

hexapose::StrutLengths lengthsFrom(const double lengths[6]) {
  hexapose::StrutLengths l;
  for (int k = 0; k < 6; ++k) l[k] = lengths[k];
  return l;
}

hexapose::imu::ImuSample sampleFrom(const hexapose_imu_sample& s) {
  hexapose::imu::ImuSample out;
  out.t = s.t;
  out.f_i = hexapose::Vec3(s.f[0], s.f[1], s.f[2]);
  out.w_i = hexapose::Vec3(s.w[0], s.w[1], s.w[2]);
  return out;
}

// The C structs mirror the C++ ones field for field and in the same order, so each
// conversion is one designated initialiser (the compiler rejects a field out of order).
hexapose::FkOptions fkOptionsFrom(const hexapose_fk_options& o) {
  return {.residual_tolerance = o.residual_tolerance,
          .max_iterations = o.max_iterations,
          .singular_rcond = o.singular_rcond,
          .max_step_position = o.max_step_position,
          .max_step_rotation = o.max_step_rotation};
}

void summaryTo(const hexapose::FkSummary& s, hexapose_fk_summary* out) {
  *out = {.status = static_cast<int>(s.status),
          .iterations = s.iterations,
          .residual = s.residual,
          .rcond = s.rcond,
          .out_of_stroke = s.out_of_stroke};
}

hexapose::fusion::CorrectorOptions correctorOptionsFrom(const hexapose_corrector_options& c) {
  hexapose::fusion::CorrectorOptions o;
  o.ekf.accel_noise_density = c.accel_noise_density;
  o.ekf.gyro_noise_density = c.gyro_noise_density;
  o.ekf.accel_bias_random_walk = c.accel_bias_random_walk;
  o.ekf.gyro_bias_random_walk = c.gyro_bias_random_walk;
  o.ekf.initial_rotation_sigma = c.initial_rotation_sigma;
  o.ekf.initial_velocity_sigma = c.initial_velocity_sigma;
  o.ekf.initial_position_sigma = c.initial_position_sigma;
  o.ekf.initial_accel_bias_sigma = c.initial_accel_bias_sigma;
  o.ekf.initial_gyro_bias_sigma = c.initial_gyro_bias_sigma;
  o.fk = fkOptionsFrom(c.fk);
  o.compliance.platform_mass = c.platform_mass;
  o.compliance.strut_stiffness = c.strut_stiffness;
  o.imu_delay = c.imu_delay;
  o.strut_length_sigma = c.strut_length_sigma;
  o.max_strut_correction = c.max_strut_correction;
  o.accel_range = c.accel_range;
  o.gyro_range = c.gyro_range;
  o.process_force_sigma = c.process_force_sigma;
  return o;
}

bool isFile(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

hexapose_status createCorrector(const hexapose_geometry* geometry, const char* machine_yaml_path,
                                const hexapose_corrector_options* options, hexapose_corrector** corrector) {
  if (corrector == nullptr)
    return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_corrector_create: corrector is NULL");
  *corrector = nullptr;
  if (geometry == nullptr) return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_corrector_create: geometry is NULL");
  hexapose_corrector_options c;
  if (options != nullptr) {
    c = *options;
  } else {
    hexapose_corrector_options_default(&c);
  }
  hexapose::fusion::CorrectorOptions o = correctorOptionsFrom(c);
  if (c.band_limit_inverse != 0) {
    if (!(c.imu_band_limit_hz >= 0.0) || !std::isfinite(c.imu_band_limit_hz) || !(c.imu_rate_hz >= 0.0) ||
        !std::isfinite(c.imu_rate_hz) || (c.imu_band_limit_hz > 0.0 && !(c.imu_rate_hz > 0.0))) {
      return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT,
                  "corrector options: band_limit_inverse needs imu_band_limit_hz >= 0 and, with a band limit, "
                  "imu_rate_hz > 0 (hexapose_corrector_options_from_sensor sets both)");
    }
    // estimate's derivation (experiments::estimateCorrectorOptions): the FIR of the sensor's band limit at its rate
    hexapose::imu::ImuModel model;
    model.accelerometer.band_limit_hz = c.imu_band_limit_hz;
    o.imu_band_limit_inverse = hexapose::fusion::imuBandLimitInverse(model, c.imu_rate_hz);
  }
  if (machine_yaml_path != nullptr) o.machine = hexapose::io::loadMachine(machine_yaml_path);
  // estimate's derivation (experiments::estimateCorrectorOptions): the sigma, then the gyro test that uses it
  hexapose::fusion::deriveEncoderNoise(geometry->geometry, o.machine.encoder_resolution, c.strut_length_sigma, &o);
  std::string why;
  if (!o.isValid(&why)) return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, ("corrector options: " + why).c_str());
  *corrector = new hexapose_corrector(geometry->geometry, o);
  return HEXAPOSE_OK;
}

}  // namespace

extern "C" {

const char* hexapose_last_error_message(void) { return g_message; }

const char* hexapose_version(void) { return HEXAPOSE_VERSION; }

const char* hexapose_fk_status_string(int status) {
  if (status < 0 || status > static_cast<int>(hexapose::FkStatus::NonFinite)) return "unknown";
  return hexapose::toString(static_cast<hexapose::FkStatus>(status));
}

const char* hexapose_corrector_status_string(int status) {
  if (status == HEXAPOSE_CORRECTOR_INVALID_ARGUMENT) return "invalid-argument";
  if (status < 0 || status > HEXAPOSE_CORRECTOR_COMMAND_NON_FINITE) return "unknown";
  return hexapose::fusion::toString(static_cast<hexapose::fusion::CorrectorStatus>(status));
}

hexapose_status hexapose_default_geometry_path(char* buffer, size_t size) {
  return guarded("hexapose_default_geometry_path", [&]() {
    if (buffer == nullptr || size == 0) {
      return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_default_geometry_path: no buffer");
    }
    const std::string file = "/hexapods/machine-tool.yaml";
    std::string tried;
    for (const char* dir : {static_cast<const char*>(std::getenv("HEXAPOSE_CONFIG_DIR")),
                            static_cast<const char*>(HEXAPOSE_INSTALL_CONFIG_DIR),
                            static_cast<const char*>(HEXAPOSE_SOURCE_CONFIG_DIR)}) {
      if (dir == nullptr || *dir == '\0') continue;
      const std::string path = dir + file;
      if (isFile(path)) {
        if (path.size() + 1 > size) {
          return fail(HEXAPOSE_ERROR_BUFFER_TOO_SMALL, "hexapose_default_geometry_path: buffer too small");
        }
        std::memcpy(buffer, path.c_str(), path.size() + 1);
        return HEXAPOSE_OK;
      }
      tried += (tried.empty() ? "" : ", ") + path;
    }
    return fail(HEXAPOSE_ERROR_NOT_FOUND, ("default geometry not found (tried " + tried + ")").c_str());
  });
}

hexapose_status hexapose_geometry_load(const char* path, hexapose_geometry** geometry) {
  return guarded("hexapose_geometry_load", [&]() {
    if (geometry == nullptr) return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_geometry_load: geometry is NULL");
    *geometry = nullptr;
    if (path == nullptr) return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_geometry_load: path is NULL");
    *geometry = new hexapose_geometry{hexapose::io::loadGeometry(path)};
    return HEXAPOSE_OK;
  });
}

hexapose_status hexapose_geometry_default(hexapose_geometry** geometry) {
  return guarded("hexapose_geometry_default", [&]() {
    if (geometry == nullptr)
      return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_geometry_default: geometry is NULL");
    *geometry = new hexapose_geometry{hexapose::defaultMachineToolGeometry()};
    return HEXAPOSE_OK;
  });
}

void hexapose_geometry_free(hexapose_geometry* geometry) { delete geometry; }

hexapose_status hexapose_geometry_joints(const hexapose_geometry* geometry, double base_b[18], double platform_p[18]) {
  if (geometry == nullptr) return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_geometry_joints: geometry is NULL");
  for (int k = 0; k < 6; ++k) {
    for (int a = 0; a < 3; ++a) {
      if (base_b != nullptr) base_b[3 * k + a] = geometry->geometry.B_b(a, k);
      if (platform_p != nullptr) platform_p[3 * k + a] = geometry->geometry.P_p(a, k);
    }
  }
  return HEXAPOSE_OK;
}

hexapose_status hexapose_geometry_home(const hexapose_geometry* geometry, double home_pose[7], double* strut_min,
                                       double* strut_max) {
  if (geometry == nullptr) return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_geometry_home: geometry is NULL");
  if (home_pose != nullptr) poseTo(geometry->geometry.T_b_p_home, home_pose);
  if (strut_min != nullptr) *strut_min = geometry->geometry.strut_min;
  if (strut_max != nullptr) *strut_max = geometry->geometry.strut_max;
  return HEXAPOSE_OK;
}

void hexapose_pose_from_rpy(const double xyz_rpy[6], double pose[7]) {
  poseTo(hexapose::Pose::fromRpy(hexapose::Vec3(xyz_rpy[3], xyz_rpy[4], xyz_rpy[5]),
                                 hexapose::Vec3(xyz_rpy[0], xyz_rpy[1], xyz_rpy[2])),
         pose);
}

void hexapose_pose_to_rpy(const double pose[7], double xyz_rpy[6]) {
  const hexapose::Pose T = poseFrom(pose);
  const hexapose::Vec3 rpy = hexapose::rpyFromRotation(T.R);
  for (int a = 0; a < 3; ++a) {
    xyz_rpy[a] = T.p[a];
    xyz_rpy[3 + a] = rpy[a];
  }
}

hexapose_status hexapose_ik(const hexapose_geometry* geometry, const double pose[7], double lengths[6],
                            unsigned* out_of_stroke) {
  if (geometry == nullptr || pose == nullptr || lengths == nullptr) {
    return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_ik: NULL geometry, pose or lengths");
  }
  const hexapose::StrutLengths l = hexapose::inverseKinematics(geometry->geometry, poseFrom(pose));
  for (int k = 0; k < 6; ++k) lengths[k] = l[k];
  if (out_of_stroke != nullptr) *out_of_stroke = hexapose::strokeViolations(geometry->geometry, l);
  return HEXAPOSE_OK;
}

void hexapose_fk_options_default(hexapose_fk_options* options) {
  if (options == nullptr) return;
  const hexapose::FkOptions d;
  options->residual_tolerance = d.residual_tolerance;
  options->max_iterations = d.max_iterations;
  options->singular_rcond = d.singular_rcond;
  options->max_step_position = d.max_step_position;
  options->max_step_rotation = d.max_step_rotation;
}

hexapose_status hexapose_fk(const hexapose_geometry* geometry, const double lengths[6], const double seed_pose[7],
                            const hexapose_fk_options* options, double pose[7], hexapose_fk_summary* summary) {
  if (geometry == nullptr || lengths == nullptr || pose == nullptr) {
    return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_fk: NULL geometry, lengths or pose");
  }
  const hexapose::FkOptions fk = options != nullptr ? fkOptionsFrom(*options) : hexapose::FkOptions{};
  const hexapose::Pose seed = seed_pose != nullptr ? poseFrom(seed_pose) : geometry->geometry.T_b_p_home;
  hexapose::Pose T;
  const hexapose::FkSummary s = hexapose::forwardKinematics(geometry->geometry, lengthsFrom(lengths), seed, &T, fk);
  poseTo(T, pose);
  if (summary != nullptr) summaryTo(s, summary);
  return HEXAPOSE_OK;
}

void hexapose_corrector_options_default(hexapose_corrector_options* options) {
  if (options == nullptr) return;
  const hexapose::fusion::CorrectorOptions d;
  options->accel_noise_density = d.ekf.accel_noise_density;
  options->gyro_noise_density = d.ekf.gyro_noise_density;
  options->accel_bias_random_walk = d.ekf.accel_bias_random_walk;
  options->gyro_bias_random_walk = d.ekf.gyro_bias_random_walk;
  options->initial_rotation_sigma = d.ekf.initial_rotation_sigma;
  options->initial_velocity_sigma = d.ekf.initial_velocity_sigma;
  options->initial_position_sigma = d.ekf.initial_position_sigma;
  options->initial_accel_bias_sigma = d.ekf.initial_accel_bias_sigma;
  options->initial_gyro_bias_sigma = d.ekf.initial_gyro_bias_sigma;
  hexapose_fk_options_default(&options->fk);
  options->platform_mass = d.compliance.platform_mass;
  options->strut_stiffness = d.compliance.strut_stiffness;
  options->imu_delay = d.imu_delay;
  options->strut_length_sigma = 0.0;  // automatic: hexapose_corrector_create
  options->max_strut_correction = d.max_strut_correction;
  options->accel_range = d.accel_range;
  options->gyro_range = d.gyro_range;
  options->process_force_sigma = d.process_force_sigma;
  options->imu_band_limit_hz = 0.0;  // no sensor: an ideal IMU (hexapose_corrector_options_from_sensor)
  options->imu_rate_hz = 0.0;
  options->band_limit_inverse = 0;
}

hexapose_status hexapose_corrector_options_from_sensor(const char* sensor_yaml_path, double rate_hz,
                                                       hexapose_corrector_options* options) {
  return guarded("hexapose_corrector_options_from_sensor", [&]() {
    if (sensor_yaml_path == nullptr || options == nullptr || !(rate_hz > 0.0)) {
      return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT,
                  "hexapose_corrector_options_from_sensor: NULL path or options, or rate_hz not > 0");
    }
    const hexapose::io::SensorConfig sensor = hexapose::io::loadSensor(sensor_yaml_path);
    if (!sensor.six_axis) {
      return fail(HEXAPOSE_ERROR_INPUT, (std::string(sensor_yaml_path) + ": key 'kind': the corrector needs a "
                                                                         "six-axis-imu, not a single-axis sensor")
                                            .c_str());
    }
    const hexapose::fusion::EkfOptions ekf = hexapose::fusion::ekfOptionsFromImuModel(sensor.imu, rate_hz);
    options->accel_noise_density = ekf.accel_noise_density;
    options->gyro_noise_density = ekf.gyro_noise_density;
    options->accel_bias_random_walk = ekf.accel_bias_random_walk;
    options->gyro_bias_random_walk = ekf.gyro_bias_random_walk;
    options->initial_rotation_sigma = ekf.initial_rotation_sigma;
    options->initial_velocity_sigma = ekf.initial_velocity_sigma;
    options->initial_position_sigma = ekf.initial_position_sigma;
    options->initial_accel_bias_sigma = ekf.initial_accel_bias_sigma;
    options->initial_gyro_bias_sigma = ekf.initial_gyro_bias_sigma;
    options->imu_delay = hexapose::fusion::imuGroupDelay(sensor.imu, rate_hz);
    options->accel_range = sensor.imu.accelerometer.range;
    options->gyro_range = sensor.imu.gyroscope.range;
    options->imu_band_limit_hz = sensor.imu.accelerometer.band_limit_hz;
    options->imu_rate_hz = rate_hz;
    return HEXAPOSE_OK;
  });
}

hexapose_status hexapose_corrector_create(const hexapose_geometry* geometry, const hexapose_corrector_options* options,
                                          hexapose_corrector** corrector) {
  return guarded("hexapose_corrector_create", [&]() { return createCorrector(geometry, nullptr, options, corrector); });
}

hexapose_status hexapose_corrector_create_with_machine(const hexapose_geometry* geometry, const char* machine_yaml_path,
                                                       const hexapose_corrector_options* options,
                                                       hexapose_corrector** corrector) {
  return guarded("hexapose_corrector_create_with_machine", [&]() {
    if (machine_yaml_path == nullptr) {
      if (corrector != nullptr) *corrector = nullptr;
      return fail(HEXAPOSE_ERROR_INVALID_ARGUMENT, "hexapose_corrector_create_with_machine: path is NULL");
    }
    return createCorrector(geometry, machine_yaml_path, options, corrector);
  });
}

void hexapose_corrector_free(hexapose_corrector* corrector) { delete corrector; }

int hexapose_corrector_reset(hexapose_corrector* corrector, const hexapose_imu_sample* imu, const double lengths[6],
                             const double seed_pose[7]) {
  if (corrector == nullptr || imu == nullptr || lengths == nullptr) return HEXAPOSE_CORRECTOR_INVALID_ARGUMENT;
  const hexapose::Pose seed = seed_pose != nullptr ? poseFrom(seed_pose) : corrector->geometry.T_b_p_home;
  return static_cast<int>(corrector->corrector.reset(sampleFrom(*imu), lengthsFrom(lengths), seed));
}

int hexapose_corrector_step(hexapose_corrector* corrector, const hexapose_imu_sample* imu, const double lengths[6],
                            const double commanded_pose[7], hexapose_corrector_output* out) {
  if (corrector == nullptr || imu == nullptr || lengths == nullptr || commanded_pose == nullptr) {
    return HEXAPOSE_CORRECTOR_INVALID_ARGUMENT;
  }
  hexapose::fusion::CorrectorOutput& o = corrector->output;
  const hexapose::fusion::CorrectorStatus status =
      corrector->corrector.step(sampleFrom(*imu), lengthsFrom(lengths), poseFrom(commanded_pose), &o);
  if (out != nullptr) {
    out->t = o.t;
    poseTo(o.T_b_p_fused, out->pose_fused);
    for (int a = 0; a < 3; ++a) out->p_b_tcp[a] = o.p_b_tcp[a];
    for (int k = 0; k < 6; ++k) {
      out->xi_error[k] = o.xi_error[k];
      out->corrections[k] = o.strut_corrections[k];
    }
    poseTo(o.T_b_p_predicted, out->pose_predicted);
    poseTo(o.T_b_p_fk, out->pose_fk);
    summaryTo(o.fk, &out->fk);
    out->fk_used_fallback = o.fk_used_fallback ? 1 : 0;
  }
  return static_cast<int>(status);
}

}  // extern "C"
