#include "hexapose/sim/simulation.hpp"

#include <algorithm>
#include <cmath>

namespace hexapose::sim {

bool IntegratorOptions::isValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0)) return fail("relative tolerance must be in (0, 1)");
  if (!(absolute_tolerance > 0.0) || !std::isfinite(absolute_tolerance)) return fail("absolute tolerance must be > 0");
  if (!(max_step >= 0.0) || !std::isfinite(max_step)) return fail("max step must be >= 0 s");
  return true;
}

bool EncoderModel::isValid(std::string* why) const {
  if (!(resolution >= 0.0 && backlash >= 0.0) || !std::isfinite(resolution + backlash)) {
    if (why != nullptr) *why = "encoder resolution and backlash must be >= 0 m";
    return false;
  }
  return true;
}

double Encoder::read(double motor) {
  const double half = 0.5 * model_.backlash;
  if (!started_) {
    play_ = motor + std::clamp(initial_offset_, -half, half);
    started_ = true;
  } else {
    play_ = std::clamp(play_, motor - half, motor + half);
  }
  if (model_.resolution > 0.0) return model_.resolution * std::round(play_ / model_.resolution);
  return play_;
}

unsigned long long runSeed(unsigned long long seed, int run) {
  unsigned long long z = seed + 0x9e3779b97f4a7c15ULL * static_cast<unsigned long long>(run + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace hexapose::sim
