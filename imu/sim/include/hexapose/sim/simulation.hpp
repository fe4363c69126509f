#pragma once
/// Options and outcomes shared by the plant simulations of hexapose::sim.
#include <string>

#include "hexapose/core/ensure.hpp"
#include "hexapose/core/enum_table.hpp"

namespace hexapose::sim {

enum class IntegratorMethod { Bdf, Adams };
inline constexpr EnumName<IntegratorMethod> kIntegratorMethodNames[] = {
    {IntegratorMethod::Bdf, "bdf"},
    {IntegratorMethod::Adams, "adams"},
};
HEXAPOSE_ENUM_TABLE(IntegratorMethod, kIntegratorMethodNames, Adams);

/// CVODE settings (SUNDIALS 6.4). Scenario files set them (`integrator:`).
struct IntegratorOptions {
  IntegratorMethod method = IntegratorMethod::Bdf;
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-10;  ///< on every state [m, m/s, rad/s, ...]
  double max_step = 0.0;              ///< [s]; 0 = no limit beyond CVODE's own
  bool isValid(std::string* why) const;
};

enum class SimStatus {
  Ok,
  IntegratorFailed,  ///< CVODE returned an error (the summary's message says which)
  NonFinite,         ///< a NaN or Inf appeared in the state
};
inline constexpr EnumName<SimStatus> kSimStatusNames[] = {
    {SimStatus::Ok, "ok"},
    {SimStatus::IntegratorFailed, "integrator_failed"},
    {SimStatus::NonFinite, "non_finite"},
};
HEXAPOSE_ENUM_TABLE(SimStatus, kSimStatusNames, NonFinite);
using ::hexapose::toString;

struct SimSummary {
  SimStatus status = SimStatus::Ok;
  long integrator_steps = 0;
  std::string message;       ///< empty when Ok
  long rhs_evaluations = 0;  ///< right-hand-side calls by the integrator
  long error_test_failures = 0;
  bool ok() const { return status == SimStatus::Ok; }
};

/// Encoder on the motor side of a strut drive: lost motion (backlash) of width `backlash`
/// [m] between the motor-side length and the reading (the reading moves only once the
/// motor pushes against one side of the play), then rounding to `resolution` [m].
struct EncoderModel {
  double resolution = 1e-6;  ///< [m]; 0 = none
  double backlash = 0.0;     ///< [m]; 0 = none
  bool isValid(std::string* why) const;
};

/// Running encoder state (hysteresis of the backlash).
class Encoder {
 public:
  /// `initial_offset` [m]: where the play stands at the first reading (reading - motor side,
  /// clamped to +-backlash / 2); 0: centred.
  explicit Encoder(const EncoderModel& model = {}, double initial_offset = 0.0)
      : model_(model), initial_offset_(initial_offset) {
    HEXAPOSE_ENSURE_VALID(model);
  }
  /// The reading for motor-side length `motor` [m].
  double read(double motor);

 private:
  EncoderModel model_;
  double initial_offset_ = 0.0;
  double play_ = 0.0;
  bool started_ = false;
};

/// A seed for run `run` (0-based) of a scenario seeded with `seed` (SplitMix64 mixing, so
/// neighbouring runs get unrelated random streams).
unsigned long long runSeed(unsigned long long seed, int run);

}  // namespace hexapose::sim
