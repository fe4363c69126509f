#pragma once
/// `hexapose estimate --closed-loop`: the estimate command's closed-loop mode (issue 10). The
/// estimate command parses the shared flags and calls runClosedLoopEstimate; the work is
/// experiments::runClosedLoop.
#include <CLI/CLI.hpp>
#include <string>

namespace hexapose::apps {

struct ClosedLoopRequest {
  bool enabled = false;                ///< --closed-loop
  std::string plots;                   ///< --plots DIR
  double integral_gain = -1.0;         ///< --integral-gain [1/s]; < 0: not given, the law's default
  double damping_gain = -1.0;          ///< --damping-gain [s]; < 0: not given, the law's default
  double compliance_tolerance = -1.0;  ///< --compliance-tolerance [-]; < 0: not given, the file's 3 sigma
  // Shared with the estimate command's own flags:
  std::string scenario, machine, sensor, out, json;
  long long seed = -1;
};

/// Adds --closed-loop, --plots, --integral-gain, --damping-gain and --compliance-tolerance to `sub`
/// (after its --machine, which --compliance-tolerance needs). The flags refuse negative, NaN and
/// infinite values (the "not given" sentinels above are never parsed from a flag).
void addClosedLoopFlags(CLI::App& sub, ClosedLoopRequest* request);

/// Runs open and closed loop on the scenario, prints the TCP error table with the rows
/// tcp_uncorrected / tcp_corrected, writes DIR/closed_loop.csv, the JSON and the figures.
/// Throws io::InputError for bad input (a refused loop, no platform model); returns 1 for a
/// failed simulation, else 0.
int runClosedLoopEstimate(const ClosedLoopRequest& request);

}  // namespace hexapose::apps
