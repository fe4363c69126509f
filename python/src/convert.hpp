#pragma once
// Shared pieces of the Python bindings: numpy <-> hexapose value conversions and the
// per-file registration functions. Poses cross the boundary as rows [x, y, z, qw, qx, qy, qz]
// (m, unit Hamilton quaternion q_b_p, conventions.md), lengths as rows [l1..l6] (m), IMU
// samples as rows [fx, fy, fz, wx, wy, wz] (m/s^2, rad/s) with their times in a separate t.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "hexapose/imu/imu_types.hpp"
#include "hexapose/kinematics/pose.hpp"

namespace hexapose::python {

namespace py = pybind11;

/// C-contiguous float64 arrays; other dtypes and layouts are converted on the way in.
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Checks that `a` is (n, cols) (or (cols,) when `allow_vector`) and returns n; raises
/// ValueError naming `what` otherwise.
py::ssize_t rowsOf(const Array& a, py::ssize_t cols, const char* what, bool allow_vector = false);

/// Pose from 7 doubles [x, y, z, qw, qx, qy, qz]; raises ValueError naming `what` and the
/// row when the quaternion is not unit within 1e-6 (NaN passes through as NaN).
Pose poseFromRow(const double* row, const char* what, py::ssize_t index);
/// Writes [x, y, z, qw, qx, qy, qz] (qw >= 0) into row.
void poseToRow(const Pose& T, double* row);
/// A single pose from a 7-vector (array, list or tuple).
Pose poseFromObject(const py::handle& object, const char* what);
/// New (n, cols) array.
Array newArray(py::ssize_t n, py::ssize_t cols);
/// (7,) array of one pose.
Array poseArray(const Pose& T);
/// Fixed-size Eigen vector as a new 1-D array.
Array vectorArray(const double* data, py::ssize_t n);

void bindKinematics(py::module_& m);
void bindCorrector(py::module_& m);
void bindSimulation(py::module_& m);

}  // namespace hexapose::python
