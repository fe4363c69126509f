// Bindings of what `hexapose simulate` and `hexapose estimate` call: the scenario reader, the
// hexapod plant run (sim::runHexapod), the offline pipeline (fusion::runPipeline) and its
// error table (fusion::errorTable). Results come back as numpy arrays; nothing goes
// through CSV files.
#include <pybind11/stl.h>

#include <cmath>
#include <iterator>
#include <memory>

#include "convert.hpp"
#include "hexapose/experiments/estimate_run.hpp"
#include "hexapose/fusion/machine_model.hpp"
#include "hexapose/fusion/pipeline.hpp"
#include "hexapose/io/errors.hpp"
#include "hexapose/io/scenario_yaml.hpp"
#include "hexapose/io/sensor_yaml.hpp"

namespace hexapose::python {
namespace {

const sim::HexapodScenario& hexapodOf(const io::ScenarioConfig& c) {
  if (!c.hexapod) throw io::InputError(c.path + ": key 'kind': needs a hexapod scenario (kind: hexapod)");
  return *c.hexapod;
}

Array posesArray(const std::vector<Pose>& poses) {
  Array a = newArray(static_cast<py::ssize_t>(poses.size()), 7);
  for (size_t i = 0; i < poses.size(); ++i) poseToRow(poses[i], a.mutable_data() + 7 * i);
  return a;
}

Array lengthsArray(const std::vector<StrutLengths>& lengths) {
  Array a = newArray(static_cast<py::ssize_t>(lengths.size()), 6);
  for (size_t i = 0; i < lengths.size(); ++i)
    std::copy(lengths[i].data(), lengths[i].data() + 6, a.mutable_data() + 6 * i);
  return a;
}

Array imuArray(const std::vector<imu::ImuSample>& samples) {
  Array a = newArray(static_cast<py::ssize_t>(samples.size()), 6);
  for (size_t i = 0; i < samples.size(); ++i) {
    double* row = a.mutable_data() + 6 * i;
    std::copy(samples[i].f_i.data(), samples[i].f_i.data() + 3, row);
    std::copy(samples[i].w_i.data(), samples[i].w_i.data() + 3, row + 3);
  }
  return a;
}

py::dict simulate(const io::ScenarioConfig& config, const py::object& seed_object, int run) {
  const sim::HexapodScenario& scenario = hexapodOf(config);
  if (run < 0) throw py::value_error("simulate: run must be >= 0");
  const uint64_t seed = seed_object.is_none() ? config.seed : seed_object.cast<uint64_t>();
  sim::HexapodRunResult r;
  {
    py::gil_scoped_release release;
    r = sim::runHexapod(scenario, seed, run);
  }
  if (!r.summary.ok()) throw std::runtime_error(config.path + ": simulation failed: " + r.summary.message);
  py::dict d;
  d["t"] = vectorArray(r.t.data(), static_cast<py::ssize_t>(r.t.size()));
  d["truth"] = posesArray(r.T_b_p);
  d["truth_tcp"] = posesArray(r.T_b_tcp);
  d["commanded"] = posesArray(r.T_b_p_commanded);
  d["commanded_lengths"] = lengthsArray(r.commanded);
  d["lengths"] = lengthsArray(r.lengths);
  d["encoders"] = lengthsArray(r.encoders);
  d["imu"] = imuArray(r.imu);
  d["imu_exact"] = imuArray(r.imu_exact);
  d["imu_bias"] = imuArray(r.imu_bias);  // the bias terms each measured sample carried (the truth of a fitted bias)
  d["g_b"] = vectorArray(r.g_b.data(), 3);
  d["time_since_power_on"] = r.time_since_power_on;
  d["seed"] = seed;
  d["integrator_steps"] = r.summary.integrator_steps;
  d["rhs_evaluations"] = r.summary.rhs_evaluations;
  return d;
}

/// The inputs of one pipeline run, owned (the C++ ExperimentData only views them).
struct Experiment {
  std::vector<imu::ImuSample> imu;
  std::vector<StrutLengths> encoders;
  std::vector<Pose> commanded;
};

Experiment experimentFrom(const Array& t, const Array& imu, const Array& encoders, const Array& commanded) {
  if (t.ndim() != 1) throw py::value_error("run_pipeline: t must be 1-D");
  const py::ssize_t n = t.shape(0);
  if (rowsOf(imu, 6, "run_pipeline: imu") != n || rowsOf(encoders, 6, "run_pipeline: encoders") != n ||
      rowsOf(commanded, 7, "run_pipeline: commanded") != n) {
    throw py::value_error("run_pipeline: t, imu, encoders and commanded must have the same number of rows");
  }
  Experiment e;
  e.imu.resize(static_cast<size_t>(n));
  e.encoders.resize(static_cast<size_t>(n));
  e.commanded.resize(static_cast<size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    const double* row = imu.data() + 6 * i;
    e.imu[i].t = t.data()[i];
    e.imu[i].f_i = Vec3(row[0], row[1], row[2]);
    e.imu[i].w_i = Vec3(row[3], row[4], row[5]);
    e.encoders[i] = Eigen::Map<const StrutLengths>(encoders.data() + 6 * i);
    e.commanded[i] = poseFromRow(commanded.data() + 7 * i, "run_pipeline: commanded", i);
  }
  return e;
}

std::vector<Pose> posesFrom(const Array& poses, const char* what) {
  const py::ssize_t n = rowsOf(poses, 7, what);
  std::vector<Pose> out(static_cast<size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) out[i] = poseFromRow(poses.data() + 7 * i, what, i);
  return out;
}

fusion::PipelineResult runPipeline(const Geometry& geometry, const fusion::CorrectorOptions& options, const Array& t,
                                   const Array& imu, const Array& encoders, const Array& commanded) {
  std::string why;
  if (!options.isValid(&why)) throw py::value_error("CorrectorOptions: " + why);
  const Experiment e = experimentFrom(t, imu, encoders, commanded);
  // Copies: another Python thread may change the options or geometry objects meanwhile.
  const fusion::CorrectorOptions o = options;
  const Geometry g = geometry;
  py::gil_scoped_release release;
  return fusion::runPipeline(g, o, fusion::ExperimentData{e.imu, e.encoders, e.commanded});
}

template <typename Get>
Array sampleArray(const fusion::PipelineResult& r, py::ssize_t cols, Get get) {
  Array a = newArray(static_cast<py::ssize_t>(r.samples.size()), cols);
  for (size_t i = 0; i < r.samples.size(); ++i) get(r.samples[i], a.mutable_data() + cols * i);
  return a;
}

py::list errorTable(const Geometry& geometry, const fusion::PipelineResult& result, const Array& truth,
                    const Array& commanded) {
  if (!result.ok()) throw py::value_error("error_table: the pipeline did not run: " + result.message);
  const std::vector<Pose> T_truth = posesFrom(truth, "error_table: truth");
  const std::vector<Pose> T_cmd = posesFrom(commanded, "error_table: commanded");
  if (T_truth.size() != result.samples.size() + 1 || T_cmd.size() != T_truth.size()) {
    throw py::value_error("error_table: truth and commanded need one row per input sample (" +
                          std::to_string(result.samples.size() + 1) + ")");
  }
  py::list rows;
  for (const fusion::ErrorRow& r : fusion::errorTable(geometry, result, T_truth, T_cmd)) {
    py::dict d;
    d["estimate"] = r.estimate;
    d["position_rms"] = r.position_rms;
    d["position_max"] = r.position_max;
    d["rotation_rms"] = r.rotation_rms;
    d["rotation_max"] = r.rotation_max;
    d["mean_fk_iterations"] = r.mean_fk_iterations >= 0.0 ? py::object(py::float_(r.mean_fk_iterations)) : py::none();
    rows.append(d);
  }
  return rows;
}

}  // namespace

void bindSimulation(py::module_& m) {
  py::class_<io::ScenarioConfig>(m, "Scenario", "A scenario read from config/scenarios/*.yaml (what `simulate` runs).")
      .def_static("load", &io::loadScenario, py::arg("path"),
                  "Loads and validates a scenario and the sensor and geometry files it names; raises "
                  "hexapose.InputError naming the file and key.")
      .def_property_readonly("name", [](const io::ScenarioConfig& c) { return c.name; })
      .def_property_readonly("path", [](const io::ScenarioConfig& c) { return c.path; })
      .def_property_readonly("kind",
                             [](const io::ScenarioConfig& c) { return c.hexapod ? "hexapod" : "strut-test-bed"; })
      .def_property_readonly("seed", [](const io::ScenarioConfig& c) { return c.seed; })
      .def_property_readonly("runs", [](const io::ScenarioConfig& c) { return c.runs; })
      .def_property_readonly("sensor_path", [](const io::ScenarioConfig& c) { return c.sensor_path; })
      .def_property_readonly(
          "geometry", [](const io::ScenarioConfig& c) { return hexapodOf(c).geometry; },
          "the hexapod's Geometry (hexapod scenarios)")
      .def_property_readonly("sample_rate_hz", [](const io::ScenarioConfig& c) { return hexapodOf(c).sample_rate_hz; })
      .def_property_readonly(
          "platform_mass", [](const io::ScenarioConfig& c) { return hexapodOf(c).platform_mass; }, "[kg]")
      .def_property_readonly(
          "strut_stiffness", [](const io::ScenarioConfig& c) { return sim::strutProperties(hexapodOf(c)).stiffness; },
          "axial stiffness of one strut implied by the scenario's mode [N/m]")
      .def_property_readonly(
          "sensor",
          [](const io::ScenarioConfig& c) {
            io::SensorConfig s;
            s.name = c.sensor_path;
            s.six_axis = true;
            s.imu = hexapodOf(c).imu;
            return s;
          },
          "the scenario's IMU model as a Sensor (hexapod scenarios)")
      .def(
          "with_sensor",
          [](const io::ScenarioConfig& c, const io::SensorConfig& sensor) {
            if (!sensor.six_axis) throw io::InputError(sensor.name + ": key 'kind': needs a six-axis-imu");
            io::ScenarioConfig copy = c;
            copy.hexapod = hexapodOf(c);
            copy.hexapod->imu = sensor.imu;
            std::string why;
            if (!copy.hexapod->isValid(&why)) throw io::InputError(sensor.name + ": " + why);
            copy.sensor_path = sensor.name;
            return copy;
          },
          py::arg("sensor"), "A copy with the IMU replaced (as `hexapose estimate --sensor`).")
      .def(
          "corrector_options",
          [](const io::ScenarioConfig& c, bool flex_model, bool band_limit_inverse) {
            // As `hexapose estimate --scenario` sets them: the sensor's noise, lag and ranges,
            // and the drawing's machine model (the scenario's nominal values, never the
            // simulated as-built truth); with a flex model the encoder noise is its
            // quantisation, resolution / sqrt(12).
            // The one derivation `estimate` uses (experiments::estimateCorrectorOptions).
            experiments::EstimateChoices choices;
            choices.no_compliance = !flex_model;
            choices.band_limit_inverse = band_limit_inverse;
            return experiments::estimateCorrectorOptions(experiments::simulatedSetup(hexapodOf(c)), choices);
          },
          py::arg("flex_model") = true, py::arg("band_limit_inverse") = false,
          "CorrectorOptions as `hexapose estimate --scenario` derives them (flex_model=False: --no-compliance, "
          "band_limit_inverse=True: --band-limit-inverse).")
      .def(
          "zero_input",
          [](const io::ScenarioConfig& c, const py::object& seed_object) {
            const uint64_t seed = seed_object.is_none() ? c.seed : seed_object.cast<uint64_t>();
            std::vector<imu::ImuSample> z;
            {
              py::gil_scoped_release release;
              z = sim::simulateHexapodZeroInput(hexapodOf(c), sim::runSeed(seed, -1));
            }
            std::vector<double> t(z.size());
            for (size_t i = 0; i < z.size(); ++i) t[i] = z[i].t;
            return py::make_tuple(vectorArray(t.data(), static_cast<py::ssize_t>(t.size())), imuArray(z));
          },
          py::arg("seed") = py::none(),
          "The static six-axis record from power-on that `simulate` writes as zero-input.csv: (t (n,), imu (n, 6)).")
      .def("simulate", &simulate, py::arg("seed") = py::none(), py::arg("run") = 0,
           "Runs the hexapod plant once (sim::runHexapod; seed None = the scenario's). Returns a dict of arrays, "
           "N samples: t (N,) [s]; truth, truth_tcp, commanded (N, 7) poses; commanded_lengths, lengths (true), "
           "encoders (N, 6) [m]; imu, imu_exact (N, 6) [fx, fy, fz, wx, wy, wz]; imu_bias (N, 6), the bias terms each "
           "measured sample carried (constant, switch-on drift, in-run Gauss-Markov and random-walk states); g_b (3,); "
           "and scalars.")
      .def("__repr__", [](const io::ScenarioConfig& c) { return "<hexapose.Scenario '" + c.name + "'>"; });

  m.def(
      "simulate",
      [](const std::string& path, const py::object& seed, int run) {
        return simulate(io::loadScenario(path), seed, run);
      },
      py::arg("scenario"), py::arg("seed") = py::none(), py::arg("run") = 0,
      "hexapose.Scenario.load(scenario).simulate(seed, run).");

  py::class_<fusion::PipelineResult>(m, "PipelineResult", "The corrector run over one experiment (n - 1 samples).")
      .def_property_readonly("ok", &fusion::PipelineResult::ok)
      .def_property_readonly("message", [](const fusion::PipelineResult& r) { return r.message; })
      .def_property_readonly("status_counts",
                             [](const fusion::PipelineResult& r) {
                               py::dict d;
                               for (const fusion::CorrectorStatus s : enumValues<fusion::CorrectorStatus>()) {
                                 d[fusion::toString(s)] = r.status_counts[s];
                               }
                               return d;
                             })
      .def_property_readonly("statuses",
                             [](const fusion::PipelineResult& r) {
                               py::list l;
                               for (const auto& s : r.samples) l.append(fusion::toString(s.status));
                               return l;
                             })
      .def_property_readonly("t",
                             [](const fusion::PipelineResult& r) {
                               return sampleArray(r, 1, [](const auto& s, double* row) { row[0] = s.output.t; })
                                   .reshape({static_cast<py::ssize_t>(r.samples.size())});
                             })
      .def_property_readonly(
          "fused",
          [](const fusion::PipelineResult& r) {
            return sampleArray(r, 7, [](const auto& s, double* row) { poseToRow(s.output.T_b_p_fused, row); });
          },
          "(n-1, 7) fused platform poses")
      .def_property_readonly("p_b_tcp",
                             [](const fusion::PipelineResult& r) {
                               return sampleArray(r, 3, [](const auto& s, double* row) {
                                 std::copy(s.output.p_b_tcp.data(), s.output.p_b_tcp.data() + 3, row);
                               });
                             })
      .def_property_readonly(
          "strut_corrections",
          [](const fusion::PipelineResult& r) {
            return sampleArray(r, 6, [](const auto& s, double* row) {
              std::copy(s.output.strut_corrections.data(), s.output.strut_corrections.data() + 6, row);
            });
          },
          "(n-1, 6) corrections to add to the commanded lengths [m]")
      .def_property_readonly("encoder_only",
                             [](const fusion::PipelineResult& r) {
                               return sampleArray(
                                   r, 7, [](const auto& s, double* row) { poseToRow(s.T_b_p_encoder_only, row); });
                             })
      .def_property_readonly("imu_only",
                             [](const fusion::PipelineResult& r) {
                               return sampleArray(r, 7,
                                                  [](const auto& s, double* row) { poseToRow(s.T_b_p_imu_only, row); });
                             })
      .def_property_readonly("fk_iterations", [](const fusion::PipelineResult& r) {
        return sampleArray(r, 1, [](const auto& s, double* row) { row[0] = s.output.fk.iterations; })
            .reshape({static_cast<py::ssize_t>(r.samples.size())});
      });

  m.def("run_pipeline", &runPipeline, py::arg("geometry"), py::arg("options"), py::arg("t"), py::arg("imu"),
        py::arg("encoders"), py::arg("commanded"),
        "fusion::runPipeline: every sample through PoseCorrector::step as a controller calls it. t (n,) [s], imu "
        "(n, 6), encoders (n, 6) [m], commanded (n, 7) poses; sample 0 at rest. Returns a PipelineResult.");
  m.def("error_table", &errorTable, py::arg("geometry"), py::arg("result"), py::arg("truth"), py::arg("commanded"),
        "fusion::errorTable: TCP error of each estimate against the truth (n, 7); a list of dicts with estimate, "
        "position_rms, position_max [m], rotation_rms, rotation_max [rad], mean_fk_iterations (None without FK).");
}

}  // namespace hexapose::python
