#include "cvode_integrator.hpp"

#include <cmath>
#include <cstring>

#include "hexapose/core/ensure.hpp"

namespace hexapose::sim::detail {

CvodeIntegrator::CvodeIntegrator(int n, Rhs rhs, void* user, const IntegratorOptions& options)
    : n_(n), rhs_(rhs), user_(user), options_(options) {
  HEXAPOSE_ENSURE_VALID(options);
  SUNContext_Create(nullptr, &ctx_);
  y_ = N_VNew_Serial(n_, ctx_);
}

CvodeIntegrator::~CvodeIntegrator() {
  if (mem_ != nullptr) CVodeFree(&mem_);
  if (LS_ != nullptr) SUNLinSolFree(LS_);
  if (NLS_ != nullptr) SUNNonlinSolFree(NLS_);
  if (A_ != nullptr) SUNMatDestroy(A_);
  if (y_ != nullptr) N_VDestroy(y_);
  if (ctx_ != nullptr) SUNContext_Free(&ctx_);
}

int CvodeIntegrator::rhsAdapter(sunrealtype t, N_Vector y, N_Vector ydot, void* self) {
  auto* me = static_cast<CvodeIntegrator*>(self);
  return me->rhs_(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), me->user_);
}

bool CvodeIntegrator::init(double t0, const double* y0) {
  std::memcpy(N_VGetArrayPointer(y_), y0, sizeof(double) * n_);
  t_ = t0;
  if (mem_ != nullptr) {
    if (CVodeReInit(mem_, t0, y_) != CV_SUCCESS) return error_ = "CVodeReInit failed", false;
    return true;
  }
  mem_ = CVodeCreate(options_.method == IntegratorMethod::Bdf ? CV_BDF : CV_ADAMS, ctx_);
  if (mem_ == nullptr) return error_ = "CVodeCreate failed", false;
  if (CVodeInit(mem_, rhsAdapter, t0, y_) != CV_SUCCESS) return error_ = "CVodeInit failed", false;
  if (CVodeSetUserData(mem_, this) != CV_SUCCESS) return error_ = "CVodeSetUserData failed", false;
  if (CVodeSStolerances(mem_, options_.relative_tolerance, options_.absolute_tolerance) != CV_SUCCESS) {
    return error_ = "CVodeSStolerances rejected the tolerances", false;
  }
  if (options_.max_step > 0.0) CVodeSetMaxStep(mem_, options_.max_step);
  CVodeSetMaxNumSteps(mem_, 100000);
  if (options_.method == IntegratorMethod::Bdf) {
    // BDF: Newton iteration with a dense direct solver (the plants are small).
    A_ = SUNDenseMatrix(n_, n_, ctx_);
    LS_ = SUNLinSol_Dense(y_, A_, ctx_);
    if (CVodeSetLinearSolver(mem_, LS_, A_) != CV_SUCCESS) return error_ = "CVodeSetLinearSolver failed", false;
  } else {
    // Adams (non-stiff): fixed-point iteration, no Jacobian and no linear solves.
    NLS_ = SUNNonlinSol_FixedPoint(y_, 0, ctx_);
    if (CVodeSetNonlinearSolver(mem_, NLS_) != CV_SUCCESS) return error_ = "CVodeSetNonlinearSolver failed", false;
  }
  initialised_ = true;
  return true;
}

bool CvodeIntegrator::advance(double t_out) {
  if (!initialised_) return error_ = "integrator not initialised", false;
  if (t_out <= t_) return true;
  double t_reached = t_;
  const int flag = CVode(mem_, t_out, y_, &t_reached, CV_NORMAL);
  if (flag < 0) {
    error_ = std::string("CVode failed at t = ") + std::to_string(t_reached) + " s: " + CVodeGetReturnFlagName(flag);
    return false;
  }
  t_ = t_reached;
  return true;
}

bool CvodeIntegrator::setStopTime(double t_stop) {
  if (!initialised_) return error_ = "integrator not initialised", false;
  if (CVodeSetStopTime(mem_, t_stop) != CV_SUCCESS) return error_ = "CVodeSetStopTime failed", false;
  return true;
}

bool CvodeIntegrator::advanceOrFail(double t, SimSummary* summary) {
  if (advance(t)) return true;
  *summary = {SimStatus::IntegratorFailed, steps(), error()};
  return false;
}

bool CvodeIntegrator::checkFinite(double t, const double* ydot, SimSummary* summary) {
  const double* y = this->y();
  bool finite = true;
  for (int j = 0; j < n_; ++j) finite = finite && std::isfinite(y[j]) && (ydot == nullptr || std::isfinite(ydot[j]));
  if (finite) return true;
  *summary = {SimStatus::NonFinite, steps(), "non-finite state at t = " + std::to_string(t) + " s"};
  return false;
}

SimSummary CvodeIntegrator::finished() const {
  SimSummary s;
  s.integrator_steps = steps();
  s.rhs_evaluations = rhsEvaluations();
  s.error_test_failures = errorTestFailures();
  return s;
}

long CvodeIntegrator::steps() const {
  long n = 0;
  if (mem_ != nullptr) CVodeGetNumSteps(mem_, &n);
  return n;
}

long CvodeIntegrator::rhsEvaluations() const {
  long n = 0;
  if (mem_ != nullptr) CVodeGetNumRhsEvals(mem_, &n);
  return n;
}

long CvodeIntegrator::errorTestFailures() const {
  long n = 0;
  if (mem_ != nullptr) CVodeGetNumErrTestFails(mem_, &n);
  return n;
}

}  // namespace hexapose::sim::detail
