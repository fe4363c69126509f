#include "hexapose/io/peer_nga.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "hexapose/io/errors.hpp"

namespace hexapose::io {

PeerRecord loadPeerRecord(const std::string& path) {
  std::ifstream in(path);
  if (!in) throwAt(path, 0, std::string("cannot open: ") + std::strerror(errno));
  PeerRecord r;
  std::string line;
  long n_line = 0;
  std::string header[4];
  for (auto& h : header) {
    if (!std::getline(in, h)) throwAt(path, n_line, "expected four header lines");
    ++n_line;
  }
  r.title = header[1];
  r.units = header[2];
  // "NPTS=   4316, DT=   .0100 SEC, ..."
  const auto npts_at = header[3].find("NPTS=");
  const auto dt_at = header[3].find("DT=");
  if (npts_at == std::string::npos || dt_at == std::string::npos) throwAt(path, 4, "expected 'NPTS= n, DT= dt SEC'");
  char* end = nullptr;
  const long npts = std::strtol(header[3].c_str() + npts_at + 5, &end, 10);
  r.dt = std::strtod(header[3].c_str() + dt_at + 3, &end);
  if (npts <= 0 || !(r.dt > 0.0) || !std::isfinite(r.dt)) throwAt(path, 4, "NPTS must be > 0 and DT finite and > 0 s");
  // NPTS is only a claim until the samples are counted: reserve no more than a real record
  // holds, so a corrupt header cannot ask for terabytes (found by tests/fuzz).
  constexpr long kMaxReserve = 1L << 20;
  r.values.reserve(static_cast<size_t>(std::min(npts, kMaxReserve)));
  while (std::getline(in, line)) {
    ++n_line;
    const char* p = line.c_str();
    for (;;) {
      while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
      if (*p == '\0') break;
      errno = 0;
      const double v = std::strtod(p, &end);
      if (end == p || errno != 0 || !std::isfinite(v)) throwAt(path, n_line, "not a number: '" + std::string(p) + "'");
      r.values.push_back(v);
      p = end;
    }
  }
  if (static_cast<long>(r.values.size()) != npts) {
    throwAt(path, n_line,
            "header says NPTS = " + std::to_string(npts) + " but the file has " + std::to_string(r.values.size()));
  }
  return r;
}

}  // namespace hexapose::io
