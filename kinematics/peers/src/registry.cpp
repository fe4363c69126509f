#include <array>

#include "factories.hpp"

namespace hexapose::fk_peers {

namespace {
constexpr std::array<const char*, 6> kNames = {"hexapose", "ceres-analytic", "ceres-autodiff",
                                               "kinsol",   "eigen-hybrj",    "rpy-newton"};
}  // namespace

std::span<const char* const> solverNames() { return kNames; }

std::unique_ptr<FkSolver> makeSolver(std::string_view name, const Geometry& geometry) {
  if (name == "hexapose") return detail::makeHexaposeNewton(geometry);
  if (name == "ceres-analytic") return detail::makeCeres(geometry, false);
  if (name == "ceres-autodiff") return detail::makeCeres(geometry, true);
  if (name == "kinsol") return detail::makeKinsol(geometry);
  if (name == "eigen-hybrj") return detail::makeHybrj(geometry);
  if (name == "rpy-newton") return detail::makeRpyNewton(geometry);
  return nullptr;
}

}  // namespace hexapose::fk_peers
