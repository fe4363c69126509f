// Bindings of the kinematics: Geometry (loaded by the io reader), ik, fk, and the C++
// reference loop that the fk figure compares against.
#include <pybind11/stl.h>

#include <array>
#include <chrono>
#include <limits>

#include "convert.hpp"
#include "hexapose/io/geometry_yaml.hpp"
#include "hexapose/kinematics/forward.hpp"
#include "hexapose/kinematics/inverse.hpp"

namespace hexapose::python {
namespace {

FkOptions fkOptions(double tolerance, int max_iterations) {
  FkOptions options;
  options.residual_tolerance = tolerance;
  options.max_iterations = max_iterations;
  std::string why;
  if (!options.isValid(&why)) throw py::value_error("fk: " + why);
  return options;
}

Array jointsArray(const Joints& joints) {
  Array a = newArray(6, 3);  // row k-1 = joint k
  auto r = a.mutable_unchecked<2>();
  for (int k = 0; k < 6; ++k) {
    for (int c = 0; c < 3; ++c) r(k, c) = joints(c, k);
  }
  return a;
}

Array ik(const Geometry& geometry, const Array& poses) {
  const py::ssize_t n = rowsOf(poses, 7, "ik: poses", true);
  Array lengths = newArray(n, 6);
  const double* in = poses.data();
  double* out = lengths.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    const StrutLengths l = inverseKinematics(geometry, poseFromRow(in + 7 * i, "ik: poses", i));
    for (int k = 0; k < 6; ++k) out[6 * i + k] = l[k];
  }
  if (poses.ndim() == 1) lengths.resize({py::ssize_t{6}});
  return lengths;
}

py::tuple fk(const Geometry& geometry, const Array& lengths, const py::object& seed_object, double tolerance,
             int max_iterations) {
  const py::ssize_t n = rowsOf(lengths, 6, "fk: lengths", true);
  const FkOptions options = fkOptions(tolerance, max_iterations);
  Pose seed = seed_object.is_none() ? geometry.T_b_p_home : poseFromObject(seed_object, "fk: seed");
  Array poses = newArray(n, 7);
  std::vector<unsigned char> statuses(static_cast<size_t>(n));
  {
    // The whole loop runs without the GIL: no Python object is touched inside.
    py::gil_scoped_release release;
    const double* in = lengths.data();
    double* out = poses.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
      Pose T_b_p;
      const FkSummary s =
          forwardKinematics(geometry, Eigen::Map<const StrutLengths>(in + 6 * i), seed, &T_b_p, options);
      statuses[static_cast<size_t>(i)] = static_cast<unsigned char>(s.status);
      if (s.converged()) {
        poseToRow(T_b_p, out + 7 * i);
        seed = T_b_p;
      } else {
        // As `hexapose fk`: never a made-up pose; the next row keeps the last good seed.
        std::fill(out + 7 * i, out + 7 * i + 7, std::numeric_limits<double>::quiet_NaN());
      }
    }
  }
  // One Python string per status value, shared by every row that has it.
  EnumArray<FkStatus, py::str> names;
  for (const FkStatus s : enumValues<FkStatus>()) names[s] = py::str(toString(s));
  py::list status_list(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    PyList_SET_ITEM(status_list.ptr(), i, names[statuses[static_cast<size_t>(i)]].inc_ref().ptr());
  }
  if (lengths.ndim() == 1) poses.resize({py::ssize_t{7}});
  return py::make_tuple(poses, status_list);
}

// The reference for the fk figure: the loop a C++ caller writes (std::vector in and out, each
// row seeded by the previous solution), timed around the loop alone; best of `repeats`.
double fkLoopCppSeconds(const Geometry& geometry, const Array& lengths, int repeats) {
  const py::ssize_t n = rowsOf(lengths, 6, "_fk_loop_cpp_seconds: lengths");
  if (repeats < 1) throw py::value_error("_fk_loop_cpp_seconds: repeats must be >= 1");
  std::vector<StrutLengths> in(static_cast<size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i)
    in[static_cast<size_t>(i)] = Eigen::Map<const StrutLengths>(lengths.data() + 6 * i);
  std::vector<Pose> out(in.size());
  std::vector<FkStatus> statuses(in.size());
  py::gil_scoped_release release;
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    Pose seed = geometry.T_b_p_home;
    for (size_t i = 0; i < in.size(); ++i) {
      const FkSummary s = forwardKinematics(geometry, in[i], seed, &out[i]);
      statuses[i] = s.status;
      if (s.converged()) seed = out[i];
    }
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return best;
}

}  // namespace

void bindKinematics(py::module_& m) {
  py::class_<Geometry>(m, "Geometry", "An immutable hexapod geometry (frames b, p, i, tcp; metres).")
      .def_static("load", &io::loadGeometry, py::arg("path"),
                  "Loads and validates a geometry YAML; raises hexapose.InputError naming the file and key.")
      .def_static("default", &defaultMachineToolGeometry,
                  "The default machine-tool hexapod (config/hexapods/machine-tool.yaml).")
      .def_property_readonly("name", [](const Geometry& g) { return g.name; })
      .def_property_readonly(
          "base_joints", [](const Geometry& g) { return jointsArray(g.B_b); }, "(6, 3) joints B_k in b [m], row k-1")
      .def_property_readonly(
          "platform_joints", [](const Geometry& g) { return jointsArray(g.P_p); },
          "(6, 3) joints P_k in p [m], row k-1")
      .def_property_readonly(
          "strut_min", [](const Geometry& g) { return g.strut_min; }, "[m]")
      .def_property_readonly(
          "strut_max", [](const Geometry& g) { return g.strut_max; }, "[m]")
      .def_property_readonly(
          "home", [](const Geometry& g) { return poseArray(g.T_b_p_home); },
          "home pose T_b_p [x, y, z, qw, qx, qy, qz]")
      .def_property_readonly(
          "imu_mount", [](const Geometry& g) { return poseArray(g.T_p_i); },
          "IMU mount T_p_i [x, y, z, qw, qx, qy, qz]")
      .def_property_readonly(
          "p_p_tcp", [](const Geometry& g) { return vectorArray(g.p_p_tcp.data(), 3); }, "TCP in p [m]")
      .def("__repr__", [](const Geometry& g) { return "<hexapose.Geometry '" + g.name + "'>"; });

  m.def("ik", &ik, py::arg("geometry"), py::arg("poses"),
        "Inverse kinematics: poses (N, 7) [x, y, z, qw, qx, qy, qz] (m, unit q_b_p) -> strut lengths (N, 6) [m]. "
        "A (7,) pose gives (6,).");
  m.def(
      "stroke_violations",
      [](const Geometry& g, const Array& lengths) {
        const py::ssize_t n = rowsOf(lengths, 6, "stroke_violations: lengths");
        py::array_t<unsigned> masks(n);
        for (py::ssize_t i = 0; i < n; ++i) {
          masks.mutable_data()[i] = strokeViolations(g, Eigen::Map<const StrutLengths>(lengths.data() + 6 * i));
        }
        return masks;
      },
      py::arg("geometry"), py::arg("lengths"),
      "Per row of lengths (N, 6): bit k-1 set when strut k is outside the stroke (0 = inside).");
  m.def("fk", &fk, py::arg("geometry"), py::arg("lengths"), py::arg("seed") = py::none(),
        py::arg("tolerance") = FkOptions{}.residual_tolerance, py::arg("max_iterations") = FkOptions{}.max_iterations,
        "Forward kinematics of lengths (N, 6) [m] by Newton on SE(3): row 1 seeded by `seed` (7 numbers) or the home "
        "pose, each later row by the previous solution. Returns (poses (N, 7), statuses); (6,) lengths give a (7,) "
        "pose: a row that did not converge "
        "is NaN and its status says why ('converged', 'max_iterations', 'singular', 'non_finite'). The loop runs in "
        "C++ without the GIL.");
  m.def("_fk_loop_cpp_seconds", &fkLoopCppSeconds, py::arg("geometry"), py::arg("lengths"), py::arg("repeats") = 1,
        "Benchmark helper: wall time [s] of the plain C++ loop of fk over the same rows (std::vector in and out), "
        "best of `repeats`; conversion from numpy is not timed.");
}

}  // namespace hexapose::python
