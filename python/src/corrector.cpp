// Bindings of the controller API: the sensor model (read by the io reader), the corrector's
// options (derived from a sensor as `hexapose estimate` derives them) and PoseCorrector.
#include <pybind11/stl.h>  // std::array <-> list (imu_band_limit_inverse), whatever its length

#include <optional>

#include "convert.hpp"
#include "hexapose/experiments/estimate_run.hpp"
#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/fusion/pose_corrector.hpp"
#include "hexapose/imu/strapdown.hpp"
#include "hexapose/io/machine_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"

namespace hexapose::python {
namespace {

imu::ImuSample imuSampleFrom(double t, const py::handle& object, const char* what) {
  const Array a = Array::ensure(object);
  if (!a || a.ndim() != 1 || a.shape(0) != 6) {
    throw py::value_error(std::string(what) + ": expected 6 numbers [fx, fy, fz, wx, wy, wz] (m/s^2, rad/s)");
  }
  imu::ImuSample s;
  s.t = t;
  s.f_i = Vec3(a.data()[0], a.data()[1], a.data()[2]);
  s.w_i = Vec3(a.data()[3], a.data()[4], a.data()[5]);
  return s;
}

StrutLengths lengthsFrom(const py::handle& object, const char* what) {
  const Array a = Array::ensure(object);
  if (!a || a.ndim() != 1 || a.shape(0) != 6) throw py::value_error(std::string(what) + ": expected 6 lengths [m]");
  return Eigen::Map<const StrutLengths>(a.data());
}

Vec3 vec3From(const py::handle& object, const char* what) {
  const Array a = Array::ensure(object);
  if (!a || a.ndim() != 1 || a.shape(0) != 3) throw py::value_error(std::string(what) + ": expected 3 numbers");
  return Vec3(a.data()[0], a.data()[1], a.data()[2]);
}

const imu::ImuModel& sixAxisImu(const io::SensorConfig& sensor, double rate_hz, const char* function) {
  if (!sensor.six_axis) throw py::value_error(sensor.name + ": key 'kind': needs a six-axis-imu");
  if (!(rate_hz > 0.0)) throw py::value_error(std::string(function) + ": rate_hz must be > 0");
  return sensor.imu;
}

fusion::CorrectorOptions forSensor(const io::SensorConfig& sensor, double rate_hz, bool band_limit_inverse) {
  return fusion::sensorCorrectorOptions(sixAxisImu(sensor, rate_hz, "CorrectorOptions.for_sensor"), rate_hz,
                                        band_limit_inverse);
}

/// What `hexapose estimate` runs on recorded files: the one derivation
/// (experiments::estimateCorrectorOptions over experiments::recordedSetup).
fusion::CorrectorOptions forEstimate(const Geometry& geometry, const io::SensorConfig& sensor, double rate_hz,
                                     const std::optional<std::string>& machine, double strut_length_sigma,
                                     double process_force_sigma, bool band_limit_inverse, bool flex_model) {
  const imu::ImuModel& model = sixAxisImu(sensor, rate_hz, "CorrectorOptions.for_estimate");
  experiments::EstimateChoices choices;
  if (machine) choices.machine = io::loadMachine(*machine);
  choices.no_compliance = !flex_model;
  choices.strut_sigma = strut_length_sigma;
  choices.process_force_sigma = process_force_sigma;
  choices.band_limit_inverse = band_limit_inverse;
  return experiments::estimateCorrectorOptions(experiments::recordedSetup(geometry, model, rate_hz), choices);
}

py::dict outputDict(fusion::CorrectorStatus status, const fusion::CorrectorOutput& o) {
  py::dict d;
  d["status"] = fusion::toString(status);
  d["t"] = o.t;
  d["pose_fused"] = poseArray(o.T_b_p_fused);
  d["pose_predicted"] = poseArray(o.T_b_p_predicted);
  d["pose_fk"] = poseArray(o.T_b_p_fk);
  d["p_b_tcp"] = vectorArray(o.p_b_tcp.data(), 3);
  d["xi_error"] = vectorArray(o.xi_error.data(), 6);
  d["strut_corrections"] = vectorArray(o.strut_corrections.data(), 6);
  d["strut_flex"] = vectorArray(o.strut_flex.data(), 6);
  d["fk_status"] = toString(o.fk.status);
  d["fk_iterations"] = o.fk.iterations;
  d["fk_residual"] = o.fk.residual;
  d["fk_used_fallback"] = o.fk_used_fallback;
  d["ekf_update"] = fusion::toString(o.ekf_update);
  return d;
}

}  // namespace

void bindCorrector(py::module_& m) {
  py::class_<io::SensorConfig>(m, "Sensor", "A sensor model read from config/sensors/*.yaml.")
      .def_static("load", &io::loadSensor, py::arg("path"),
                  "Loads a sensor file; raises hexapose.InputError naming the file and key.")
      .def_property_readonly("name", [](const io::SensorConfig& s) { return s.name; })
      .def_property_readonly("six_axis", [](const io::SensorConfig& s) { return s.six_axis; })
      .def("__repr__", [](const io::SensorConfig& s) { return "<hexapose.Sensor '" + s.name + "'>"; });

  py::class_<fusion::CorrectorOptions>(m, "CorrectorOptions",
                                       "Options of PoseCorrector (fusion/pose_corrector.hpp); SI units.")
      .def(py::init<>())
      .def_static("for_sensor", &forSensor, py::arg("sensor"), py::arg("rate_hz"),
                  py::arg("band_limit_inverse") = false,
                  "EKF noise from the sensor's data-sheet terms and the IMU filter lag undone, as `hexapose estimate` "
                  "sets them (fusion::ekfOptionsFromImuModel, fusion::imuGroupDelay, the sensor's ranges; "
                  "band_limit_inverse=True: imu_band_limit_inverse = imu_band_limit_inverse(sensor, rate_hz), as "
                  "--band-limit-inverse); no machine model.")
      .def_static("for_estimate", &forEstimate, py::arg("geometry"), py::arg("sensor"), py::arg("rate_hz"),
                  py::arg("machine") = py::none(), py::arg("strut_length_sigma") = 0.0,
                  py::arg("process_force_sigma") = 0.0, py::arg("band_limit_inverse") = false,
                  py::arg("flex_model") = true,
                  "The options `hexapose estimate` runs on recorded files, by its own derivation "
                  "(experiments::estimateCorrectorOptions): the sensor's noise, lag and ranges at rate_hz [Hz], the "
                  "machine file's model (machine: a path; hexapose.InputError naming the file and key), "
                  "strut_length_sigma [m] (0: automatic, fusion::deriveEncoderNoise), process_force_sigma [N] "
                  "(--process-force-sigma), band_limit_inverse (--band-limit-inverse), flex_model=False "
                  "(--no-compliance).")
      .def(
          "load_machine",
          [](fusion::CorrectorOptions& o, const std::string& path, const Geometry* geometry) {
            o.machine = io::loadMachine(path);
            if (geometry != nullptr) {
              fusion::deriveEncoderNoise(*geometry, o.machine.encoder_resolution, 0.0, &o);  // estimate's step
            } else {
              fusion::useEncoderResolution(o.machine.encoder_resolution, &o);
            }
          },
          py::arg("path"), py::arg("geometry") = nullptr,
          "Uses the machine model of a machine file (`hexapose commission`, docs/formats.md) and, when the "
          "file states the encoders' resolution, strut_length_sigma = resolution / sqrt(12) (as `hexapose "
          "estimate --machine`); with a geometry also the holding-gyro test, i.e. estimate's whole last step "
          "(derive_encoder_noise with an automatic sigma); without one call adapt_to_holding_gyro(geometry) "
          "after. Raises hexapose.InputError naming the file and key.")
      .def(
          "derive_encoder_noise",
          [](fusion::CorrectorOptions& o, const Geometry& geometry, double strut_length_sigma,
             const std::optional<double>& encoder_resolution) {
            fusion::deriveEncoderNoise(geometry, encoder_resolution.value_or(o.machine.encoder_resolution),
                                       strut_length_sigma, &o);
          },
          py::arg("geometry"), py::arg("strut_length_sigma") = 0.0, py::arg("encoder_resolution") = py::none(),
          "The last derivation step `hexapose estimate` and the C API take once the IMU noise and the machine "
          "model are set (fusion::deriveEncoderNoise): a given strut_length_sigma [m] is used as it is; 0 means "
          "automatic: resolution / sqrt(12) with the flex model (encoder_resolution [m]; None: the machine "
          "file's), else the corrector's default; then the holding-gyro test (adapt_to_holding_gyro).")
      .def(
          "adapt_to_holding_gyro",
          [](fusion::CorrectorOptions& o, const Geometry& geometry) {
            return fusion::adaptToHoldingGyro(geometry, &o);
          },
          py::arg("geometry"),
          "As `hexapose estimate` does after the machine model and strut sigma are set: a gyro quiet against the "
          "encoders (e.g. the navigation-grade IMU with a flex model) gets the holding-gyro options "
          "(fusion::adaptToHoldingGyro). Returns True when it changed the options.")
      .def(
          "set_nominal_machine",
          [](fusion::CorrectorOptions& o, double platform_mass, const py::object& platform_inertia,
             double strut_stiffness, double strut_damping, double encoder_backlash, const py::object& imu_lever_arm) {
            o.machine = fusion::nominalMachineModel(platform_mass, vec3From(platform_inertia, "platform_inertia"),
                                                    strut_stiffness, strut_damping, encoder_backlash,
                                                    vec3From(imu_lever_arm, "imu_lever_arm"));
          },
          py::arg("platform_mass"), py::arg("platform_inertia"), py::arg("strut_stiffness"),
          py::arg("strut_damping") = 0.0, py::arg("encoder_backlash") = 0.0, py::arg("imu_lever_arm"),
          "The drawing's machine model (fusion::nominalMachineModel): mass [kg], principal inertia (3) [kg m^2], "
          "strut stiffness [N/m] and damping [N s/m], encoder backlash [m], IMU lever arm p_p_i (3) [m].")
      .def_property_readonly(
          "has_flex_model", [](const fusion::CorrectorOptions& o) { return o.machine.flex.enabled(); },
          "True when the machine model predicts the strut flex.")
      .def(
          "clear_flex_model", [](fusion::CorrectorOptions& o) { o.machine.flex = {}; },
          "Leaves the strut flex out of the machine model (as `hexapose estimate --no-compliance`).")
      .def_readwrite("strut_length_sigma", &fusion::CorrectorOptions::strut_length_sigma, "[m]")
      .def_readwrite("process_force_sigma", &fusion::CorrectorOptions::process_force_sigma,
                     "[N] a process force on the tool (1-sigma per axis of b); its flex enters the readings' noise")
      .def_readwrite("imu_delay", &fusion::CorrectorOptions::imu_delay, "[s]")
      .def_readwrite("imu_band_limit_inverse", &fusion::CorrectorOptions::imu_band_limit_inverse,
                     "FIR c0 + c1 z^-1 + ... applied to each IMU sample in place of imu_delay's lead "
                     "(imu_band_limit_inverse(sensor, rate_hz)); all zero (the default): off. A list; assign a "
                     "list of the same length.")
      .def_readwrite("max_strut_correction", &fusion::CorrectorOptions::max_strut_correction, "[m]")
      .def_readwrite(
          "consider_analysis", &fusion::CorrectorOptions::consider_analysis,
          "Carry the consider analysis's covariance beside the filter's (the compliance and CoM priors "
          "with their whole sensitivity; off by default); the estimate is the same either way, on costs ~50 % "
          "more per step.")
      .def_property(
          "platform_mass", [](const fusion::CorrectorOptions& o) { return o.compliance.platform_mass; },
          [](fusion::CorrectorOptions& o, double v) { o.compliance.platform_mass = v; },
          "strut compliance model: moving mass [kg]; 0 disables")
      .def_property(
          "strut_stiffness", [](const fusion::CorrectorOptions& o) { return o.compliance.strut_stiffness; },
          [](fusion::CorrectorOptions& o, double v) { o.compliance.strut_stiffness = v; },
          "strut compliance model: axial stiffness of one strut [N/m]; 0 disables")
      .def_property(
          "fk_tolerance", [](const fusion::CorrectorOptions& o) { return o.fk.residual_tolerance; },
          [](fusion::CorrectorOptions& o, double v) { o.fk.residual_tolerance = v; }, "[m]")
      .def_property(
          "fk_max_iterations", [](const fusion::CorrectorOptions& o) { return o.fk.max_iterations; },
          [](fusion::CorrectorOptions& o, int v) { o.fk.max_iterations = v; })
      .def_property(
          "accel_noise_density", [](const fusion::CorrectorOptions& o) { return o.ekf.accel_noise_density; },
          [](fusion::CorrectorOptions& o, double v) { o.ekf.accel_noise_density = v; }, "[m/s^2/sqrt(Hz)]")
      .def_property(
          "gyro_noise_density", [](const fusion::CorrectorOptions& o) { return o.ekf.gyro_noise_density; },
          [](fusion::CorrectorOptions& o, double v) { o.ekf.gyro_noise_density = v; }, "[rad/s/sqrt(Hz)]")
      .def_property(
          "gate_chi2", [](const fusion::CorrectorOptions& o) { return o.ekf.gate_chi2; },
          [](fusion::CorrectorOptions& o, double v) { o.ekf.gate_chi2 = v; })
      .def(
          "check",
          [](const fusion::CorrectorOptions& o) {
            std::string why;
            if (!o.isValid(&why)) throw py::value_error("CorrectorOptions: " + why);
          },
          "Raises ValueError saying why the options are invalid.");

  m.def(
      "imu_band_limit_inverse",
      [](const io::SensorConfig& sensor, double rate_hz) {
        return fusion::imuBandLimitInverse(sixAxisImu(sensor, rate_hz, "imu_band_limit_inverse"), rate_hz);
      },
      py::arg("sensor"), py::arg("rate_hz"),
      "The causal FIR [c0, c1, ...] that undoes the sensor's accelerometer band limit at rate_hz [Hz] "
      "(fusion::imuBandLimitInverse), the value for CorrectorOptions.imu_band_limit_inverse; [1, 0, ...] "
      "without a band limit.");

  py::class_<fusion::PoseCorrector>(m, "PoseCorrector",
                                    "The controller's per-cycle corrector (fusion::PoseCorrector): strapdown, "
                                    "IMU-seeded FK, EKF fusion, pose error, strut corrections.")
      .def(py::init([](const Geometry& geometry, const fusion::CorrectorOptions& options) {
             std::string why;
             if (!options.isValid(&why)) throw py::value_error("CorrectorOptions: " + why);
             return fusion::PoseCorrector(geometry, options);
           }),
           py::arg("geometry"), py::arg("options") = fusion::CorrectorOptions{})
      .def(
          "reset",
          [](fusion::PoseCorrector& c, double t, const py::object& imu, const py::object& lengths,
             const py::object& seed, const py::object& accel_bias, const py::object& gyro_bias) {
            imu::ImuBias bias;
            if (!accel_bias.is_none()) bias.b_a = vec3From(accel_bias, "reset: accel_bias");
            if (!gyro_bias.is_none()) bias.b_g = vec3From(gyro_bias, "reset: gyro_bias");
            const Pose T_seed = poseFromObject(seed, "reset: seed");
            return std::string(fusion::toString(
                c.reset(imuSampleFrom(t, imu, "reset: imu"), lengthsFrom(lengths, "reset: lengths"), T_seed, bias)));
          },
          py::arg("t"), py::arg("imu"), py::arg("lengths"), py::arg("seed"), py::arg("accel_bias") = py::none(),
          py::arg("gyro_bias") = py::none(),
          "Starts at rest at time t [s]: imu [fx, fy, fz, wx, wy, wz], measured lengths (6) [m], FK seed pose (7). "
          "Returns the status name ('ok' when the start FK converged).")
      .def(
          "step",
          [](fusion::PoseCorrector& c, double t, const py::object& imu, const py::object& lengths,
             const py::object& commanded) {
            const imu::ImuSample sample = imuSampleFrom(t, imu, "step: imu");
            const StrutLengths l = lengthsFrom(lengths, "step: lengths");
            const Pose T_cmd = poseFromObject(commanded, "step: commanded");
            fusion::CorrectorOutput out;
            const fusion::CorrectorStatus status = c.step(sample, l, T_cmd, &out);
            return outputDict(status, out);
          },
          py::arg("t"), py::arg("imu"), py::arg("lengths"), py::arg("commanded"),
          "One control cycle: time t [s], imu [fx, fy, fz, wx, wy, wz], measured lengths (6) [m], commanded pose (7). "
          "Returns a dict: status, t, pose_fused, pose_predicted, pose_fk (7 each), p_b_tcp (3), xi_error (6), "
          "strut_corrections (6, add to the commanded lengths [m]), strut_flex (6), fk_status, fk_iterations, "
          "fk_residual, fk_used_fallback, ekf_update.")
      .def_property_readonly(
          "gravity", [](const fusion::PoseCorrector& c) { return vectorArray(c.gravity().data(), 3); }, "g_b [m/s^2]");
}

}  // namespace hexapose::python
