// The `hexapose` command: a table of subcommands (see subcommand.hpp), one file each.
#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "hexapose/io/errors.hpp"
#include "subcommand.hpp"

namespace hexapose::apps {
namespace {
std::vector<SubcommandSpec>& table() {
  static std::vector<SubcommandSpec> specs;
  return specs;
}
}  // namespace

bool registerSubcommand(const SubcommandSpec& spec) {
  table().push_back(spec);
  return true;
}

std::vector<SubcommandSpec> registeredSubcommands() {
  auto specs = table();
  std::sort(specs.begin(), specs.end(),
            [](const SubcommandSpec& a, const SubcommandSpec& b) { return std::string(a.name) < b.name; });
  return specs;
}

}  // namespace hexapose::apps

int main(int argc, char** argv) {
  using namespace hexapose::apps;
  CLI::App app{
      "hexapose: tool-centre-point pose of a Gough-Stewart hexapod from a platform IMU and the six strut "
      "encoders. SI units everywhere (m, s, rad, m/s^2, rad/s); file formats in docs/formats.md."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hexapose " HEXAPOSE_VERSION);
  std::map<CLI::App*, std::pair<std::string, Runner>> runners;
  for (const auto& spec : registeredSubcommands()) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.description);
    runners[sub] = {spec.name, spec.setup(*sub)};
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print and exit 0; a bad flag or value is bad input like any other:
    // one line that names the flag and exit 2 (subcommand.hpp), not CLI11's two lines and code.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string where;
    for (const CLI::App* sub : app.get_subcommands()) where = std::string(" ") + sub->get_name();
    std::fprintf(stderr, "hexapose%s: error: %s\n", where.c_str(), e.what());
    return 2;
  }
  for (auto& [sub, entry] : runners) {
    if (!sub->parsed()) continue;
    try {
      return entry.second();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hexapose %s: error: %s\n", entry.first.c_str(), e.what());
      return 2;
    }
  }
  return 2;
}
