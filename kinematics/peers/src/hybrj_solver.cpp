// Eigen's unsupported HybridNonLinearSolver: MINPACK's hybrj (Powell's dogleg hybrid method
// with Broyden rank-one updates between Jacobian evaluations) with the analytic Jacobian, on
// f(x) = l(T(x)) - l in the chart of chart.hpp. Set up as MINPACK's hybrj1 driver does for a
// small dense system (internal column scaling, factor = 100, maxfev = 100 (n + 1)); the solver
// object and its workspace are created once. Tolerance: xtol (relative, on the scaled x whose
// norm is ~|p| ~ 1 m); 1e-9 is the loosest power of ten that reaches 1e-9 m / 1e-9 rad on
// every tracking, cold and imu case (measured with fk-bench).
#include <unsupported/Eigen/NonLinearOptimization>

#include "chart.hpp"
#include "factories.hpp"

namespace hexapose::fk_peers::detail {
namespace {

namespace H = Eigen::HybridNonLinearSolverSpace;
// hybrj's statuses as fk-bench reports them; any other one is Failed, "ImproperInputParameters".
constexpr PeerOutcome<H::Status> kHybrjOutcomes[] = {
    {H::RelativeErrorTooSmall, SolveStatus::Converged, "RelativeErrorTooSmall"},
    {H::TooManyFunctionEvaluation, SolveStatus::MaxIterations, "TooManyFunctionEvaluation"},
    {H::TolTooSmall, SolveStatus::Stalled, "TolTooSmall"},
    {H::NotMakingProgressJacobian, SolveStatus::Stalled, "NotMakingProgressJacobian"},
    {H::NotMakingProgressIterations, SolveStatus::Stalled, "NotMakingProgressIterations"},
    {H::UserAsked, SolveStatus::NonFinite, "UserAsked(non_finite)"},
};

struct ChartFunctor {
  const Geometry* g = nullptr;
  StrutLengths lengths = StrutLengths::Zero();
  Mat3 R0 = Mat3::Identity();

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& fvec) const {
    Vec6 f;
    const bool ok = evaluateChart(*g, lengths, R0, Vec6(x), &f, nullptr);
    fvec = f;
    return ok ? 0 : -1;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& fjac) const {
    Vec6 f;
    Mat66 J;
    const bool ok = evaluateChart(*g, lengths, R0, Vec6(x), &f, &J);
    fjac = J;
    return ok ? 0 : -1;
  }
};

class HybrjFk final : public FkSolver {
 public:
  explicit HybrjFk(const Geometry& g) : g_(g), x_(6), solver_(functor_) {
    functor_.g = &g_;
    solver_.parameters.xtol = 1e-9;
    solver_.parameters.maxfev = 100 * (6 + 1);
    solver_.parameters.factor = 100.0;
  }
  const char* name() const override { return "eigen-hybrj"; }

  SolveResult solve(const StrutLengths& lengths, const Pose& seed) override {
    SolveResult out;
    if (rejectNonFiniteInput(lengths, seed, &out)) return out;
    functor_.lengths = lengths;
    functor_.R0 = seed.R;
    x_ << seed.p, 0.0, 0.0, 0.0;
    const H::Status status = solver_.solve(x_);
    out.T_b_p = chartPose(seed.R, Vec6(x_));
    out.iterations = static_cast<int>(solver_.iter) - 1;
    setPeerOutcome(kHybrjOutcomes, status, {H::ImproperInputParameters, SolveStatus::Failed, "ImproperInputParameters"},
                   &out);
    return out;
  }

 private:
  Geometry g_;
  ChartFunctor functor_;
  Eigen::VectorXd x_;
  Eigen::HybridNonLinearSolver<ChartFunctor> solver_;
};

}  // namespace

std::unique_ptr<FkSolver> makeHybrj(const Geometry& geometry) { return std::make_unique<HybrjFk>(geometry); }

}  // namespace hexapose::fk_peers::detail
