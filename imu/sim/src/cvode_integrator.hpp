#pragma once
// A thin RAII wrapper of SUNDIALS CVODE 6.4 (serial vector, dense direct linear solver for
// BDF): the plants of this module hand it a right-hand side and step it to output times.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <functional>
#include <string>

#include "hexapose/sim/simulation.hpp"

namespace hexapose::sim::detail {

class CvodeIntegrator {
 public:
  /// rhs(t, y, ydot) with raw arrays of length n; returns 0 on success.
  using Rhs = int (*)(double t, const double* y, double* ydot, void* user);

  CvodeIntegrator(int n, Rhs rhs, void* user, const IntegratorOptions& options);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Sets the initial state at t0 (copies n values).
  bool init(double t0, const double* y0);
  /// Integrates to t_out; on success returns true and y() holds the state at t_out.
  bool advance(double t_out);
  /// Makes the next advance() stop exactly at t_stop instead of stepping past it and
  /// interpolating (one call per advance; CVODE drops the stop time once reached).
  bool setStopTime(double t_stop);
  const double* y() const { return N_VGetArrayPointer(y_); }
  long steps() const;
  long rhsEvaluations() const;
  long errorTestFailures() const;
  const std::string& error() const { return error_; }

  /// The plants' sampling loop in one place: advance() to t and check the state (and, when
  /// given, its n derivatives) for NaN and infinity. On failure returns false with *summary
  /// IntegratorFailed or NonFinite (naming t).
  bool checkFinite(double t, const double* ydot, SimSummary* summary);
  bool advanceOrFail(double t, SimSummary* summary);
  /// The summary of a finished run: Ok with the integrator's counters.
  SimSummary finished() const;

 private:
  static int rhsAdapter(sunrealtype t, N_Vector y, N_Vector ydot, void* self);
  int n_;
  Rhs rhs_;
  void* user_;
  IntegratorOptions options_;
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver LS_ = nullptr;
  SUNNonlinearSolver NLS_ = nullptr;
  void* mem_ = nullptr;
  double t_ = 0.0;
  bool initialised_ = false;
  std::string error_;
};

}  // namespace hexapose::sim::detail
