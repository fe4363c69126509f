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
#include <memory>
#include <type_traits>

#include "chart.hpp"
#include "factories.hpp"

namespace hexapose::fk_peers::detail {
namespace {

// KINSOL's return flags as fk-bench reports them; any other flag is Failed, "KIN_FAILURE".
constexpr PeerOutcome<int> kKinsolOutcomes[] = {
    {KIN_SUCCESS, SolveStatus::Converged, "KIN_SUCCESS"},
    {KIN_INITIAL_GUESS_OK, SolveStatus::Converged, "KIN_INITIAL_GUESS_OK"},
    {KIN_STEP_LT_STPTOL, SolveStatus::Stalled, "KIN_STEP_LT_STPTOL"},
    {KIN_MAXITER_REACHED, SolveStatus::MaxIterations, "KIN_MAXITER_REACHED"},
    {KIN_LINESEARCH_NONCONV, SolveStatus::Stalled, "KIN_LINESEARCH_NONCONV"},
    {KIN_MXNEWT_5X_EXCEEDED, SolveStatus::Failed, "KIN_MXNEWT_5X_EXCEEDED"},
    {KIN_LSETUP_FAIL, SolveStatus::Singular, "KIN_LSETUP_FAIL"},
    {KIN_LSOLVE_FAIL, SolveStatus::Singular, "KIN_LSOLVE_FAIL"},
    {KIN_SYSFUNC_FAIL, SolveStatus::NonFinite, "KIN_SYSFUNC_FAIL"},
    {KIN_FIRST_SYSFUNC_ERR, SolveStatus::NonFinite, "KIN_SYSFUNC_FAIL"},
    {KIN_REPTD_SYSFUNC_ERR, SolveStatus::NonFinite, "KIN_SYSFUNC_FAIL"},
};

// A SUNDIALS object owned by a unique_ptr whose deleter is its SUNDIALS free function, so
// that a constructor that stops half-way and the destructor free exactly what exists.
template <auto Free>
struct FreeWith {
  template <typename Handle>
  void operator()(Handle handle) const {
    Free(handle);
  }
};
template <typename Handle, auto Free>
using Owned = std::unique_ptr<std::remove_pointer_t<Handle>, FreeWith<Free>>;
void freeContext(SUNContext ctx) { SUNContext_Free(&ctx); }
void freeKinsol(void* mem) { KINFree(&mem); }

class KinsolFk final : public FkSolver {
 public:
  explicit KinsolFk(const Geometry& g) : g_(g) {
    SUNContext ctx = nullptr;
    SUNContext_Create(nullptr, &ctx);
    ctx_.reset(ctx);
    u_.reset(N_VNew_Serial(6, ctx));
    scale_.reset(N_VNew_Serial(6, ctx));
    N_VConst(1.0, scale_.get());
    N_VConst(0.0, u_.get());
    A_.reset(SUNDenseMatrix(6, 6, ctx));
    ls_.reset(SUNLinSol_Dense(u_.get(), A_.get(), ctx));
    mem_.reset(KINCreate(ctx));
    void* mem = mem_.get();
    KINInit(mem, &KinsolFk::residual, u_.get());
    KINSetUserData(mem, this);
    KINSetLinearSolver(mem, ls_.get(), A_.get());
    KINSetJacFn(mem, &KinsolFk::jacobian);
    KINSetMaxSetupCalls(mem, 1);
    KINSetFuncNormTol(mem, 1e-10);
    KINSetScaledStepTol(mem, 1e-15);
    KINSetNumMaxIters(mem, 50);
    KINSetPrintLevel(mem, 0);
    KINSetErrHandlerFn(mem, &KinsolFk::silent, nullptr);
  }
  KinsolFk(const KinsolFk&) = delete;
  KinsolFk& operator=(const KinsolFk&) = delete;

  const char* name() const override { return "kinsol"; }

  SolveResult solve(const StrutLengths& lengths, const Pose& seed) override {
    SolveResult out;
    if (rejectNonFiniteInput(lengths, seed, &out)) return out;
    lengths_ = lengths;
    R0_ = seed.R;
    double* u = N_VGetArrayPointer(u_.get());
    u[0] = seed.p.x();
    u[1] = seed.p.y();
    u[2] = seed.p.z();
    u[3] = u[4] = u[5] = 0.0;
    const int flag = KINSol(mem_.get(), u_.get(), KIN_LINESEARCH, scale_.get(), scale_.get());
    long iterations = 0;
    KINGetNumNonlinSolvIters(mem_.get(), &iterations);
    out.iterations = static_cast<int>(iterations);
    out.T_b_p = chartPose(R0_, Eigen::Map<const Vec6>(u));
    setPeerOutcome(kKinsolOutcomes, flag, {0, SolveStatus::Failed, "KIN_FAILURE"}, &out);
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
  // Declared in creation order, so they are freed in reverse: the solver before its linear
  // solver, matrix, vectors and context.
  Owned<SUNContext, &freeContext> ctx_;
  Owned<N_Vector, &N_VDestroy> u_;
  Owned<N_Vector, &N_VDestroy> scale_;
  Owned<SUNMatrix, &SUNMatDestroy> A_;
  Owned<SUNLinearSolver, &SUNLinSolFree> ls_;
  Owned<void*, &freeKinsol> mem_;
};

}  // namespace

std::unique_ptr<FkSolver> makeKinsol(const Geometry& geometry) { return std::make_unique<KinsolFk>(geometry); }

}  // namespace hexapose::fk_peers::detail
