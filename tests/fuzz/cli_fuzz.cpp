// libFuzzer target: the command-line parsing of every subcommand. The input is the argument
// list, one argument per line (argv[1] is the subcommand). The subcommand table is built as
// apps/hexapose.cpp builds it (every apps/commands/*.cpp registers itself) and the arguments
// are parsed, but no command runs. A bad flag must end as a CLI11 ParseError (what main turns
// into a usage message and an exit code); anything else escaping is a finding.
#include <CLI/CLI.hpp>
#include <map>
#include <string>
#include <vector>

#include "subcommand.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hexapose::apps;
  std::vector<std::string> args{"hexapose"};
  std::string current;
  for (size_t i = 0; i < size && args.size() < 64; ++i) {
    if (data[i] == '\n' || data[i] == '\0') {
      args.push_back(current);
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  if (!current.empty()) args.push_back(current);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());

  CLI::App app{"hexapose"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hexapose");
  std::map<CLI::App*, Runner> runners;
  for (const auto& spec : registeredSubcommands()) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.description);
    runners[sub] = spec.setup(*sub);
  }
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
    // --help, --version and every malformed flag: main prints the usage and exits.
  }
  return 0;
}
