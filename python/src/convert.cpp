// numpy <-> hexapose value conversions shared by the binding files.
#include "convert.hpp"

#include <cmath>
#include <cstdio>

namespace hexapose::python {

py::ssize_t rowsOf(const Array& a, py::ssize_t cols, const char* what, bool allow_vector) {
  if (allow_vector && a.ndim() == 1 && a.shape(0) == cols) return 1;
  if (a.ndim() != 2 || a.shape(1) != cols) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw py::value_error(std::string(what) + ": expected an array of shape (N, " + std::to_string(cols) + "), got " +
                          shape);
  }
  return a.shape(0);
}

Pose poseFromRow(const double* row, const char* what, py::ssize_t index) {
  const Eigen::Quaterniond q(row[3], row[4], row[5], row[6]);
  const double norm = q.norm();
  if (std::isfinite(norm) && std::abs(norm - 1.0) > 1e-6) {
    char text[160];
    std::snprintf(text, sizeof text, "%s: row %zd: quaternion norm %.9g is not 1 (within 1e-6)", what,
                  static_cast<ssize_t>(index), norm);
    throw py::value_error(text);
  }
  if (!std::isfinite(norm)) {
    Pose T;
    T.R.setConstant(std::nan(""));
    T.p.setConstant(std::nan(""));
    return T;
  }
  return Pose::fromQuaternion(q, Vec3(row[0], row[1], row[2]));
}

void poseToRow(const Pose& T, double* row) {
  const Eigen::Quaterniond q = T.quaternion();
  row[0] = T.p.x();
  row[1] = T.p.y();
  row[2] = T.p.z();
  row[3] = q.w();
  row[4] = q.x();
  row[5] = q.y();
  row[6] = q.z();
}

Pose poseFromObject(const py::handle& object, const char* what) {
  const Array a = Array::ensure(object);
  if (!a || a.ndim() != 1 || a.shape(0) != 7) {
    throw py::value_error(std::string(what) + ": expected 7 numbers [x, y, z, qw, qx, qy, qz]");
  }
  return poseFromRow(a.data(), what, 0);
}

Array newArray(py::ssize_t n, py::ssize_t cols) { return Array({n, cols}); }

Array poseArray(const Pose& T) {
  Array a(7);
  poseToRow(T, a.mutable_data());
  return a;
}

Array vectorArray(const double* data, py::ssize_t n) {
  Array a(n);
  std::copy(data, data + n, a.mutable_data());
  return a;
}

}  // namespace hexapose::python
