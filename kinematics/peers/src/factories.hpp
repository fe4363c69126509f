#pragma once
// Constructors of the individual solvers (one .cpp each); registry.cpp maps names to them.
#include <cstddef>
#include <memory>

#include "hexapose/fk_peers/solver.hpp"

namespace hexapose::fk_peers::detail {

std::unique_ptr<FkSolver> makeHexaposeNewton(const Geometry& geometry);
std::unique_ptr<FkSolver> makeCeres(const Geometry& geometry, bool autodiff);
std::unique_ptr<FkSolver> makeKinsol(const Geometry& geometry);
std::unique_ptr<FkSolver> makeHybrj(const Geometry& geometry);
std::unique_ptr<FkSolver> makeRpyNewton(const Geometry& geometry);

/// What every peer returns without solving: out->T_b_p = seed and, when the lengths or the
/// seed are not finite, NonFinite "non_finite_input" (then true: the caller returns *out).
inline bool rejectNonFiniteInput(const StrutLengths& lengths, const Pose& seed, SolveResult* out) {
  out->T_b_p = seed;
  if (lengths.allFinite() && seed.allFinite()) return false;
  out->status = SolveStatus::NonFinite;
  out->detail = "non_finite_input";
  return true;
}

/// One row of a peer's table from its own termination code to fk-bench's status and detail.
template <typename Code>
struct PeerOutcome {
  Code code;
  SolveStatus status;
  const char* detail;  ///< static string
};

/// Sets out->status and out->detail from the row of `table` for `code`, or to the fallback.
template <typename Code, std::size_t N>
void setPeerOutcome(const PeerOutcome<Code> (&table)[N], Code code, const PeerOutcome<Code>& fallback,
                    SolveResult* out) {
  const PeerOutcome<Code>* row = &fallback;
  for (const PeerOutcome<Code>& r : table) {
    if (r.code == code) {
      row = &r;
      break;
    }
  }
  out->status = row->status;
  out->detail = row->detail;
}

}  // namespace hexapose::fk_peers::detail
