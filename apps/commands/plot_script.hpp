#pragma once
/// Running a shipped plot script (apps/plots/*.py; installed in share/hexapose/plots) on a
/// folder of CSV files: found relative to the running binary (common.hpp shippedDir), run
/// with Debian's interpreter and matplotlib, without a shell (no quoting of the folder name).
#include <string>

namespace hexapose::apps {

/// Runs `/usr/bin/python3 <plots dir>/<script> <folder>` and waits for it. Returns true when
/// it exited with 0; otherwise prints one line to stderr starting with `who` and returns false.
bool runPlotScript(const char* who, const std::string& script, const std::string& folder);

}  // namespace hexapose::apps
