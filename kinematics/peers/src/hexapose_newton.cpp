// hexapose's own Newton FK behind the common interface (options at their defaults).
#include "factories.hpp"
#include "hexapose/kinematics/forward.hpp"

namespace hexapose::fk_peers::detail {
namespace {

class HexaposeNewton final : public FkSolver {
 public:
  explicit HexaposeNewton(const Geometry& g) : g_(g) {}
  const char* name() const override { return "hexapose"; }
  SolveResult solve(const StrutLengths& lengths, const Pose& seed) override {
    SolveResult r;
    const FkSummary s = forwardKinematics(g_, lengths, seed, &r.T_b_p, options_);
    r.iterations = s.iterations;
    r.detail = toString(s.status);
    switch (s.status) {
      case FkStatus::Converged:
        r.status = SolveStatus::Converged;
        break;
      case FkStatus::MaxIterations:
        r.status = SolveStatus::MaxIterations;
        break;
      case FkStatus::Singular:
        r.status = SolveStatus::Singular;
        break;
      case FkStatus::NonFinite:
        r.status = SolveStatus::NonFinite;
        break;
    }
    return r;
  }

 private:
  Geometry g_;
  FkOptions options_;
};

}  // namespace

std::unique_ptr<FkSolver> makeHexaposeNewton(const Geometry& geometry) {
  return std::make_unique<HexaposeNewton>(geometry);
}

}  // namespace hexapose::fk_peers::detail
