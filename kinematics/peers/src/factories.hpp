#pragma once
// Constructors of the individual solvers (one .cpp each); registry.cpp maps names to them.
#include <memory>

#include "hexapose/fk_peers/solver.hpp"

namespace hexapose::fk_peers::detail {

std::unique_ptr<FkSolver> makeHexaposeNewton(const Geometry& geometry);
std::unique_ptr<FkSolver> makeCeres(const Geometry& geometry, bool autodiff);
std::unique_ptr<FkSolver> makeKinsol(const Geometry& geometry);
std::unique_ptr<FkSolver> makeHybrj(const Geometry& geometry);
std::unique_ptr<FkSolver> makeRpyNewton(const Geometry& geometry);

}  // namespace hexapose::fk_peers::detail
