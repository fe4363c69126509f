// The Python module `hexapose` (issue 11): numpy arrays in and out over the kinematics, the
// controller, the simulator and the estimator, the same library calls the CLI makes.
#include "convert.hpp"
#include "hexapose/io/errors.hpp"

PYBIND11_MODULE(hexapose, m) {
  namespace py = pybind11;
  m.doc() =
      "hexapose: TCP pose of a Gough-Stewart hexapod from a platform IMU and strut encoders. Poses are rows [x, y, z, "
      "qw, qx, qy, qz] (m, unit q_b_p), lengths rows [l1..l6] (m), IMU rows [fx, fy, fz, wx, wy, wz] (m/s^2, rad/s).";
  // A bad input file or argument: the io readers' message names the file, line and key.
  m.attr("__version__") = HEXAPOSE_PYTHON_VERSION;
  py::register_exception<hexapose::io::InputError>(m, "InputError", PyExc_ValueError);
  hexapose::python::bindKinematics(m);
  hexapose::python::bindCorrector(m);
  hexapose::python::bindSimulation(m);
}
