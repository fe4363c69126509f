#include "banded_solver.hpp"

#include <ceres/manifold.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "banded_normal.hpp"

namespace hexapose::commission::detail {
namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// The variable blocks' ambient values, chain then border, and their bounds.
struct Blocks {
  std::vector<double*> x;    ///< the problem's memory
  std::vector<int> size;     ///< ambient
  std::vector<int> ambient;  ///< offset in the ambient vector
  std::vector<int> tangent;  ///< offset in the tangent vector
  std::vector<const ceres::Manifold*> manifold;
  Eigen::VectorXd lower, upper;  ///< ambient bounds (+-inf when none)
  bool bounded = false;
  long ambient_size = 0;

  void get(Eigen::VectorXd* v) const {
    v->resize(ambient_size);
    for (size_t k = 0; k < x.size(); ++k) std::copy(x[k], x[k] + size[k], v->data() + ambient[k]);
  }
  void set(const Eigen::VectorXd& v) const {
    for (size_t k = 0; k < x.size(); ++k) std::copy(v.data() + ambient[k], v.data() + ambient[k] + size[k], x[k]);
  }
};

Blocks blocksOf(const ceres::Problem& problem, const BandedLayout& L) {
  Blocks b;
  int a = 0, t = 0;
  auto add = [&](double* x) {
    b.x.push_back(x);
    b.size.push_back(problem.ParameterBlockSize(x));
    b.ambient.push_back(a);
    b.tangent.push_back(t);
    b.manifold.push_back(problem.GetManifold(x));
    a += b.size.back();
    t += problem.ParameterBlockTangentSize(x);
  };
  for (double* x : L.chain) add(x);
  for (double* x : L.border) add(x);
  b.ambient_size = a;
  b.lower.resize(a);
  b.upper.resize(a);
  for (size_t k = 0; k < b.x.size(); ++k) {
    for (int i = 0; i < b.size[k]; ++i) {
      double lo = problem.GetParameterLowerBound(b.x[k], i), hi = problem.GetParameterUpperBound(b.x[k], i);
      if (lo <= -std::numeric_limits<double>::max()) lo = -std::numeric_limits<double>::infinity();
      if (hi >= std::numeric_limits<double>::max()) hi = std::numeric_limits<double>::infinity();
      b.lower[b.ambient[k] + i] = lo;
      b.upper[b.ambient[k] + i] = hi;
      b.bounded = b.bounded || std::isfinite(lo) || std::isfinite(hi);
    }
  }
  return b;
}

/// x_new = Plus(x, dx) projected onto the bounds, and the tangent step actually taken.
bool plusProjected(const Blocks& b, const Eigen::VectorXd& x, const Eigen::VectorXd& dx, Eigen::VectorXd* x_new,
                   Eigen::VectorXd* taken) {
  x_new->resize(b.ambient_size);
  *taken = dx;
  for (size_t k = 0; k < b.x.size(); ++k) {
    const double* xk = x.data() + b.ambient[k];
    double* yk = x_new->data() + b.ambient[k];
    const double* dk = dx.data() + b.tangent[k];
    if (b.manifold[k] == nullptr) {
      for (int i = 0; i < b.size[k]; ++i) yk[i] = xk[i] + dk[i];
    } else if (!b.manifold[k]->Plus(xk, dk, yk)) {
      return false;
    }
    if (!b.bounded) continue;
    bool clamped = false;
    for (int i = 0; i < b.size[k]; ++i) {
      const double lo = b.lower[b.ambient[k] + i], hi = b.upper[b.ambient[k] + i];
      double v = std::clamp(yk[i], lo, hi);
      // A step that stops at a bound (stepToBounds) lands on it, not a rounding error away.
      const double snap = 1e-14 * std::max(1.0, std::abs(xk[i]));
      if (std::abs(v - lo) <= snap) v = lo;
      if (std::abs(v - hi) <= snap) v = hi;
      clamped = clamped || v != yk[i];
      yk[i] = v;
    }
    if (!clamped) continue;
    double* tk = taken->data() + b.tangent[k];
    if (b.manifold[k] == nullptr) {
      for (int i = 0; i < b.size[k]; ++i) tk[i] = yk[i] - xk[i];
    } else if (!b.manifold[k]->Minus(yk, xk, tk)) {
      return false;
    }
  }
  return x_new->allFinite();
}

/// The largest alpha <= 1 with Plus(x, alpha dx) inside the bounds for every coordinate not
/// already at its bound (the manifolds here are linear: the ambient step scales with alpha).
double stepToBounds(const Blocks& b, const Eigen::VectorXd& x, const Eigen::VectorXd& dx) {
  double alpha = 1.0;
  if (!b.bounded) return alpha;
  std::vector<double> y;
  for (size_t k = 0; k < b.x.size(); ++k) {
    const double* xk = x.data() + b.ambient[k];
    y.resize(static_cast<size_t>(b.size[k]));
    const double* dk = dx.data() + b.tangent[k];
    if (b.manifold[k] == nullptr) {
      for (int i = 0; i < b.size[k]; ++i) y[static_cast<size_t>(i)] = xk[i] + dk[i];
    } else if (!b.manifold[k]->Plus(xk, dk, y.data())) {
      continue;  // plusProjected reports it
    }
    for (int i = 0; i < b.size[k]; ++i) {
      const double lo = b.lower[b.ambient[k] + i], hi = b.upper[b.ambient[k] + i];
      const double xi = xk[i], yi = y[static_cast<size_t>(i)];
      const double tol = 1e-12 * std::max(1.0, std::abs(xi));
      if (yi < lo && xi > lo + tol) alpha = std::min(alpha, (lo - xi) / (yi - xi));
      if (yi > hi && xi < hi - tol) alpha = std::min(alpha, (hi - xi) / (yi - xi));
    }
  }
  return std::max(alpha, 0.0);
}

/// Border tangent coordinates held this step: those that are one ambient coordinate (the
/// block's PlusJacobian column a unit vector) sitting at a bound the descent direction -g
/// pushes through.
std::vector<int> heldCoordinates(const Blocks& b, const BandedLayout& L, const Eigen::VectorXd& x,
                                 const Eigen::VectorXd& g) {
  std::vector<int> held;
  if (!b.bounded) return held;
  const size_t first_border = L.chain.size();
  for (size_t k = first_border; k < b.x.size(); ++k) {
    const int a = b.size[k], t = static_cast<int>(L.border_tangent[k - first_border]);
    RowMajorMatrix plus = RowMajorMatrix::Identity(a, t);
    if (b.manifold[k] != nullptr && !b.manifold[k]->PlusJacobian(x.data() + b.ambient[k], plus.data())) continue;
    for (int c = 0; c < t; ++c) {
      int row = -1;
      for (int i = 0; i < a; ++i) {
        if (plus(i, c) == 0.0) continue;
        row = plus(i, c) == 1.0 && row == -1 ? i : -2;
      }
      if (row < 0) continue;
      const int ai = b.ambient[k] + row, ti = b.tangent[k] + c;
      const double tol = 1e-12 * std::max(1.0, std::abs(x[ai]));
      if ((x[ai] <= b.lower[ai] + tol && g[ti] > 0.0) || (x[ai] >= b.upper[ai] - tol && g[ti] < 0.0))
        held.push_back(ti - 6 * L.n());
    }
  }
  return held;
}

/// The projected gradient's max norm (Ceres: |x - Plus(x, -g)|_inf, projected).
double projectedGradientNorm(const Blocks& b, const Eigen::VectorXd& x, const Eigen::VectorXd& g) {
  Eigen::VectorXd y, taken;
  if (!plusProjected(b, x, -g, &y, &taken)) return std::numeric_limits<double>::infinity();
  return (y - x).lpNorm<Eigen::Infinity>();
}

}  // namespace

bool BandedSolverOptions::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (bandwidth < 0 || threads < 1 || max_iterations < 0) return fail("bandwidth >= 0, threads >= 1, iterations >= 0");
  if (!(function_tolerance >= 0.0 && gradient_tolerance >= 0.0 && parameter_tolerance >= 0.0))
    return fail("tolerances must be >= 0");
  if (!(min_trust_region_radius > 0.0 && initial_trust_region_radius >= min_trust_region_radius &&
        max_trust_region_radius >= initial_trust_region_radius))
    return fail("trust region radii: 0 < min <= initial <= max");
  if (!(min_lm_diagonal > 0.0 && max_lm_diagonal >= min_lm_diagonal)) return fail("0 < min_lm_diagonal <= max");
  if (!(min_relative_decrease > 0.0 && min_relative_decrease < 1.0)) return fail("min_relative_decrease in (0, 1)");
  return true;
}

std::string BandedSolverSummary::report() const {
  char buf[768];
  std::snprintf(buf, sizeof buf,
                "Banded Levenberg-Marquardt: %s (%s)\n"
                "  iterations %d (%d successful), cost %.9e -> %.9e\n"
                "  time %.3f s: Jacobian and H %.3f s (%d), cost only %.3f s (%d), linear solver %.3f s (%d)\n",
                toString(status), message.c_str(), iterations, successful_steps, initial_cost, final_cost,
                total_seconds, jacobian_seconds, jacobian_evaluations, cost_seconds, cost_evaluations, linear_seconds,
                factorizations);
  return buf;
}

BandedSolverSummary solveBanded(ceres::Problem& problem, const std::vector<double*>& chain,
                                const BandedSolverOptions& o, NormalEquations* information) {
  const auto start = Clock::now();
  BandedSolverSummary s;
  auto finish = [&](BandedSolverStatus status, const std::string& message) {
    s.status = status;
    s.message = message;
    s.total_seconds = secondsSince(start);
    return s;
  };
  std::string why;
  if (!o.isValid(&why)) return finish(BandedSolverStatus::Failed, "options: " + why);
  BandedLayout L;
  if (!makeBandedLayout(problem, chain, o.bandwidth, o.threads, &L, &why))
    return finish(BandedSolverStatus::Failed, why);
  const Blocks blocks = blocksOf(problem, L);
  const int n = L.n(), P = L.P, N = L.tangentSize();

  Eigen::VectorXd x, x_new, dx, taken, Hdx;
  blocks.get(&x);
  if (!x.allFinite()) return finish(BandedSolverStatus::Failed, "a parameter is not finite at the start");
  NormalEquations H, F;
  auto linearise = [&]() {
    const auto t0 = Clock::now();
    const bool ok = evaluateBanded(L, o.threads, &H, nullptr, &why);
    s.jacobian_seconds += secondsSince(t0);
    ++s.jacobian_evaluations;
    return ok;
  };
  if (!linearise()) return finish(BandedSolverStatus::Failed, "at the start: " + why);
  double cost = H.cost;
  s.initial_cost = s.final_cost = cost;
  // Ceres' Jacobi scaling 1 / (1 + |column|), fixed at the start: the damping is
  // clamp(diag(J^T J) scaled) in the scaled space.
  Eigen::VectorXd jacobi = H.diagonal();
  for (int i = 0; i < N; ++i) jacobi[i] = 1.0 / (1.0 + std::sqrt(std::max(jacobi[i], 0.0)));
  double radius = o.initial_trust_region_radius, decrease_factor = 2.0;
  int invalid = 0;
  if (o.progress) std::printf("iter      cost      cost_change  |gradient|   |step|    tr_ratio  tr_radius\n");
  if (o.progress) std::printf("%4d  %.6e  %.2e  %.2e  %.2e  %.2e  %.2e\n", 0, cost, 0.0, 0.0, 0.0, 0.0, radius);

  BandedSolverStatus status = BandedSolverStatus::NoConvergence;
  std::string message = "maximum number of iterations reached";
  while (true) {
    const double gradient_norm = projectedGradientNorm(blocks, x, H.g);
    if (gradient_norm <= o.gradient_tolerance) {
      status = BandedSolverStatus::Converged;
      message = "gradient tolerance reached";
      break;
    }
    if (s.iterations >= o.max_iterations) break;
    ++s.iterations;

    // (H + mu D) dx = -g, held coordinates fixed.
    const auto t_linear = Clock::now();
    const Eigen::VectorXd diag = H.diagonal();
    const double mu = 1.0 / radius;
    auto damping = [&](int i) {
      const double s2 = jacobi[i] * jacobi[i];
      return mu * std::clamp(diag[i] * s2, o.min_lm_diagonal, o.max_lm_diagonal) / s2;
    };
    Eigen::VectorXd mu_d(N);
    for (int i = 0; i < N; ++i) mu_d[i] = damping(i);
    F = H;
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < 6; ++k) F.a(j, 0)(k, k) += mu_d[6 * j + k];
    for (int i = 0; i < P; ++i) F.C(i, i) += mu_d[6 * n + i];
    Eigen::VectorXd rhs = -H.g;
    for (int i : heldCoordinates(blocks, L, x, H.g)) {
      F.B.col(i).setZero();
      F.C.row(i).setZero();
      F.C.col(i).setZero();
      F.C(i, i) = 1.0;
      rhs[6 * n + i] = 0.0;
    }
    bool valid = factorChain(&F, o.threads, &why);
    Eigen::LLT<Eigen::MatrixXd> schur;
    if (valid) {
      schur.compute(F.C);
      valid = schur.info() == Eigen::Success;
      if (!valid) why = "the damped Schur complement of the border is not positive definite";
    }
    if (valid) {
      solveFactored(F, schur, rhs, &dx);
      valid = dx.allFinite();
      if (!valid) why = "the step is not finite";
    }
    ++s.factorizations;
    s.linear_seconds += secondsSince(t_linear);

    double cost_new = std::numeric_limits<double>::infinity(), model = 0.0, step_norm = 0.0;
    double alpha = 1.0;
    if (valid) {
      // A step that crosses a bound stops there (the coordinate is held from then on): a
      // projected Gauss-Newton step can be far worse than its model (an invalid step each
      // time on exact data).
      alpha = stepToBounds(blocks, x, dx);
      valid = plusProjected(blocks, x, alpha * dx, &x_new, &taken);
      if (!valid) why = "a manifold's Plus failed or the step is not finite";
    }
    if (valid) {
      // The model decrease -(g.s + s.H.s / 2), s = alpha dx. (H + mu D) dx = -g makes
      // dx.H.dx = -g.dx - dx.mu D.dx (Madsen and Nielsen's form), no product with H: dx.H.dx of
      // the normal equations loses the small |J dx| of an ill-conditioned problem (exact data)
      // to rounding. A step the projection changed further takes the product.
      const double g_dx = H.g.dot(dx), dx_h_dx = -g_dx - dx.dot(mu_d.cwiseProduct(dx));
      if ((taken - alpha * dx).norm() <= 1e-12 * alpha * dx.norm()) {
        model = -alpha * g_dx - 0.5 * alpha * alpha * dx_h_dx;
      } else {
        H.multiply(taken, &Hdx);
        model = -(H.g.dot(taken) + 0.5 * taken.dot(Hdx));
      }
      step_norm = (x_new - x).norm();
      if (!(model > 0.0)) {
        // Rounding (an ill-conditioned H, e.g. exact data): Ceres' model from J itself.
        const auto t_model = Clock::now();
        valid = modelDecrease(L, o.threads, taken, &model, &why);
        s.jacobian_seconds += secondsSince(t_model);
        ++s.jacobian_evaluations;
      }
      if (valid && !(model > 0.0)) {  // Ceres: a step the model does not decrease is invalid
        valid = false;
        why = "the model decrease is not positive";
      }
    }
    if (valid) {
      blocks.set(x_new);
      const auto t_cost = Clock::now();
      valid = evaluateBanded(L, o.threads, nullptr, &cost_new, &why);
      s.cost_seconds += secondsSince(t_cost);
      ++s.cost_evaluations;
      if (!valid) blocks.set(x);
    }
    if (!valid) {
      if (o.progress) std::printf("%4d  invalid step (%s), radius %.2e\n", s.iterations, why.c_str(), radius);
      if (++invalid >= o.max_consecutive_invalid_steps) {
        status = BandedSolverStatus::Failed;
        message = std::to_string(invalid) + " consecutive invalid steps: " + why;
        break;
      }
      radius /= decrease_factor;
      decrease_factor *= 2.0;
      if (radius < o.min_trust_region_radius) {
        status = BandedSolverStatus::Failed;
        message = "the trust region radius fell below its minimum after invalid steps: " + why;
        break;
      }
      continue;
    }
    invalid = 0;
    const double cost_change = cost - cost_new;
    const double ratio = cost_change / model;
    if (o.progress)
      std::printf("%4d  %.6e  %.2e  %.2e  %.2e  %.2e  %.2e\n", s.iterations, cost_new, cost_change, gradient_norm,
                  step_norm, ratio, radius);
    const bool parameter_converged = step_norm <= o.parameter_tolerance * (x.norm() + o.parameter_tolerance);
    const bool function_converged = std::abs(cost_change) <= o.function_tolerance * cost;
    if (parameter_converged || function_converged) {
      // As Ceres: the candidate that meets a tolerance is not taken (x stays the last accepted
      // iterate, whose H the rank check below uses).
      blocks.set(x);
      --s.iterations;  // as Ceres counts: the terminating candidate is no iteration
      status = BandedSolverStatus::Converged;
      char buf[160];
      if (parameter_converged) {
        std::snprintf(buf, sizeof buf, "parameter tolerance reached: |step| %.3e", step_norm);
      } else {
        std::snprintf(buf, sizeof buf, "function tolerance reached: |cost_change|/cost %.3e <= %.3e",
                      std::abs(cost_change) / cost, o.function_tolerance);
      }
      message = buf;
      break;
    }
    const bool accept = ratio > o.min_relative_decrease;
    if (accept) {
      x = x_new;
      cost = cost_new;
      ++s.successful_steps;
      radius = std::min(o.max_trust_region_radius, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * ratio - 1.0, 3)));
      decrease_factor = 2.0;
    } else {
      blocks.set(x);
      radius /= decrease_factor;
      decrease_factor *= 2.0;
    }
    if (!accept) {
      if (radius < o.min_trust_region_radius) {
        status = BandedSolverStatus::Converged;
        message = "minimum trust region radius reached";
        break;
      }
      continue;
    }
    if (!linearise()) {
      status = BandedSolverStatus::Failed;
      message = "the Jacobian at an accepted step: " + why;
      break;
    }
  }
  s.final_cost = cost;
  blocks.set(x);

  if (o.check_rank && status != BandedSolverStatus::Failed && N > 0) {
    const auto t_linear = Clock::now();
    F = H;
    double pivot = 0.0;
    std::string rank_why;
    bool singular = !factorChain(&F, o.threads, &rank_why, &pivot);
    if (!singular && !(pivot > o.min_reciprocal_condition)) {
      singular = true;
      rank_why = "a chain pivot is " + std::to_string(pivot) + " of its diagonal";
    }
    int entry = -1;
    const double rcond = singular ? 1.0 : scaledReciprocalCondition(F.C, &entry);
    if (!singular && entry >= 0) {
      singular = true;
      rank_why = "border entry " + std::to_string(entry) + " has no information";
    } else if (!singular && !(rcond > o.min_reciprocal_condition)) {
      singular = true;
      rank_why = "the border's Schur complement has reciprocal condition " + std::to_string(rcond);
    }
    ++s.factorizations;
    s.linear_seconds += secondsSince(t_linear);
    if (singular) {
      status = BandedSolverStatus::RankDeficient;
      message += "; but J^T J is singular at the solution (" + rank_why + ")";
    }
  }
  if (information != nullptr && status != BandedSolverStatus::Failed) *information = std::move(H);
  return finish(status, message);
}

}  // namespace hexapose::commission::detail
