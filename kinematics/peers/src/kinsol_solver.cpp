// SUNDIALS KINSOL 6.4: Newton's method with a line search (KIN_LINESEARCH) and a dense direct
// linear solver (SUNDenseMatrix + SUNLinSol_Dense) on f(x) = l(T(x)) - l in the chart of
// chart.hpp, with the exact analytic Jacobian (KINSetJacFn). Set up as the KINSOL guide
// suggests for a small dense system: KINCreate/KINInit/SUNDenseMatrix/SUNLinSol_Dense once in
// the constructor, and the Jacobian re-evaluated at every iteration (KINSetMaxSetupCalls 1:
// exact rather than modified Newton, since a 6x6 Jacobian costs almost nothing).
// Unit scaling (SI metres and radians are of the same order here).
// Tolerances: fnormtol on max_k |f_k| [m]; 1e-10 is the loosest power of ten that reaches
// 1e-9 m / 1e-9 rad on every tracking, cold and imu case (measured with fk-bench). The scaled
// step tolerance is set far below it so KINSOL stops on the residual, not on a short step.
#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstring>

#include "chart.hpp"
#include "factories.hpp"

namespace hexapose::fk_peers::detail {
namespace {

class KinsolFk final : public FkSolver {
 public:
  explicit KinsolFk(const Geometry& g) : g_(g) {
    SUNContext_Create(nullptr, &ctx_);
    u_ = N_VNew_Serial(6, ctx_);
    scale_ = N_VNew_Serial(6, ctx_);
    N_VConst(1.0, scale_);
    N_VConst(0.0, u_);
    A_ = SUNDenseMatrix(6, 6, ctx_);
    ls_ = SUNLinSol_Dense(u_, A_, ctx_);
    mem_ = KINCreate(ctx_);
    KINInit(mem_, &KinsolFk::residual, u_);
    KINSetUserData(mem_, this);
    KINSetLinearSolver(mem_, ls_, A_);
    KINSetJacFn(mem_, &KinsolFk::jacobian);
    KINSetMaxSetupCalls(mem_, 1);
    KINSetFuncNormTol(mem_, 1e-10);
    KINSetScaledStepTol(mem_, 1e-15);
    KINSetNumMaxIters(mem_, 50);
    KINSetPrintLevel(mem_, 0);
    KINSetErrHandlerFn(mem_, &KinsolFk::silent, nullptr);
  }
  ~KinsolFk() override {
    KINFree(&mem_);
    SUNLinSolFree(ls_);
    SUNMatDestroy(A_);
    N_VDestroy(u_);
    N_VDestroy(scale_);
    SUNContext_Free(&ctx_);
  }
  KinsolFk(const KinsolFk&) = delete;
  KinsolFk& operator=(const KinsolFk&) = delete;

  const char* name() const override { return "kinsol"; }

  SolveResult solve(const StrutLengths& lengths, const Pose& seed) override {
    SolveResult out;
    out.T_b_p = seed;
    if (!lengths.allFinite() || !seed.allFinite()) {
      out.status = SolveStatus::NonFinite;
      out.detail = "non_finite_input";
      return out;
    }
    lengths_ = lengths;
    R0_ = seed.R;
    double* u = N_VGetArrayPointer(u_);
    u[0] = seed.p.x();
    u[1] = seed.p.y();
    u[2] = seed.p.z();
    u[3] = u[4] = u[5] = 0.0;
    const int flag = KINSol(mem_, u_, KIN_LINESEARCH, scale_, scale_);
    long iterations = 0;
    KINGetNumNonlinSolvIters(mem_, &iterations);
    out.iterations = static_cast<int>(iterations);
    out.T_b_p = chartPose(R0_, Eigen::Map<const Vec6>(u));
    switch (flag) {
      case KIN_SUCCESS:
        out.status = SolveStatus::Converged;
        out.detail = "KIN_SUCCESS";
        break;
      case KIN_INITIAL_GUESS_OK:
        out.status = SolveStatus::Converged;
        out.detail = "KIN_INITIAL_GUESS_OK";
        break;
      case KIN_STEP_LT_STPTOL:
        out.status = SolveStatus::Stalled;
        out.detail = "KIN_STEP_LT_STPTOL";
        break;
      case KIN_MAXITER_REACHED:
        out.status = SolveStatus::MaxIterations;
        out.detail = "KIN_MAXITER_REACHED";
        break;
      case KIN_LINESEARCH_NONCONV:
        out.status = SolveStatus::Stalled;
        out.detail = "KIN_LINESEARCH_NONCONV";
        break;
      case KIN_MXNEWT_5X_EXCEEDED:
        out.status = SolveStatus::Failed;
        out.detail = "KIN_MXNEWT_5X_EXCEEDED";
        break;
      case KIN_LSETUP_FAIL:
      case KIN_LSOLVE_FAIL:
        out.status = SolveStatus::Singular;
        out.detail = flag == KIN_LSETUP_FAIL ? "KIN_LSETUP_FAIL" : "KIN_LSOLVE_FAIL";
        break;
      case KIN_SYSFUNC_FAIL:
      case KIN_FIRST_SYSFUNC_ERR:
      case KIN_REPTD_SYSFUNC_ERR:
        out.status = SolveStatus::NonFinite;
        out.detail = "KIN_SYSFUNC_FAIL";
        break;
      default:
        out.status = SolveStatus::Failed;
        out.detail = "KIN_FAILURE";
        break;
    }
    return out;
  }

 private:
  static int residual(N_Vector u, N_Vector f, void* user_data) {
    auto* self = static_cast<KinsolFk*>(user_data);
    Vec6 fv;
    const bool ok =
        evaluateChart(self->g_, self->lengths_, self->R0_, Eigen::Map<const Vec6>(N_VGetArrayPointer(u)), &fv, nullptr);
    Eigen::Map<Vec6>(N_VGetArrayPointer(f)) = fv;
    return ok ? 0 : -1;  // negative: unrecoverable, KINSOL stops with KIN_SYSFUNC_FAIL
  }
  static int jacobian(N_Vector u, N_Vector /*fu*/, SUNMatrix J, void* user_data, N_Vector /*tmp1*/, N_Vector /*tmp2*/) {
    auto* self = static_cast<KinsolFk*>(user_data);
    Vec6 fv;
    Mat66 Jm;
    const bool ok =
        evaluateChart(self->g_, self->lengths_, self->R0_, Eigen::Map<const Vec6>(N_VGetArrayPointer(u)), &fv, &Jm);
    std::memcpy(SUNDenseMatrix_Data(J), Jm.data(), sizeof(double) * 36);  // both column-major
    return ok ? 0 : -1;
  }
  static void silent(int, const char*, const char*, char*, void*) {}

  Geometry g_;
  StrutLengths lengths_ = StrutLengths::Zero();
  Mat3 R0_ = Mat3::Identity();
  SUNContext ctx_ = nullptr;
  N_Vector u_ = nullptr;
  N_Vector scale_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  void* mem_ = nullptr;
};

}  // namespace

std::unique_ptr<FkSolver> makeKinsol(const Geometry& geometry) { return std::make_unique<KinsolFk>(geometry); }

}  // namespace hexapose::fk_peers::detail
