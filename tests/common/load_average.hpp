#pragma once
/// The machine's load as /proc/loadavg gives it (one line, newline removed; "?" when it
/// cannot be read): the benchmarks print it beside every timing they report.
#include <cstdio>
#include <string>

namespace hexapose::test {

inline std::string loadAverage() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (f == nullptr) return "?";
  char text[128] = {};
  if (std::fgets(text, sizeof text, f) == nullptr) text[0] = 0;
  std::fclose(f);
  std::string s = text;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

}  // namespace hexapose::test
