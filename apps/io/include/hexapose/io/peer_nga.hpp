#pragma once
/// PEER NGA strong-motion record files (.AT2 acceleration [g], .VT2 velocity [cm/s], .DT2
/// displacement [cm]): four header lines, the fourth giving `NPTS= n, DT= dt SEC`, then the
/// samples, several per line. Used as real reference data for the integrators.
#include <string>
#include <vector>

namespace hexapose::io {

struct PeerRecord {
  std::string title;           ///< header line 2
  std::string units;           ///< header line 3, e.g. "ACCELERATION TIME SERIES IN UNITS OF G"
  double dt = 0.0;             ///< sample interval [s]
  std::vector<double> values;  ///< in the file's units
};

/// Reads a record; throws InputError naming file and line on a malformed header, a bad
/// number or a sample count different from NPTS.
PeerRecord loadPeerRecord(const std::string& path);

}  // namespace hexapose::io
