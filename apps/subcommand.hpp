#pragma once
/// The subcommand table of the `hexapose` command. Each apps/commands/*.cpp registers one
/// subcommand at static-initialisation time, so adding a subcommand touches one new file:
///
///   namespace {
///   hexapose::apps::Runner setup(CLI::App& sub) {
///     auto o = std::make_shared<Options>();
///     sub.add_option("--geometry", o->geometry, "hexapod geometry YAML");
///     return [o] { return run(*o); };   // returns the process exit code
///   }
///   const bool registered = hexapose::apps::registerSubcommand({"ik", "pose -> lengths", setup});
///   }
///
/// Runners throw io::InputError (or any std::exception) for bad input; main prints it as
/// one line and exits with 2, as it does a flag CLI11 refuses (unknown, missing, not a number,
/// out of a check's range). A runner returns 1 for a numerical failure it has reported.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace hexapose::apps {

using Runner = std::function<int()>;

struct SubcommandSpec {
  const char* name;
  const char* description;
  Runner (*setup)(CLI::App& sub);
};

/// Adds a subcommand to the table; returns true (for use in a static initialiser).
bool registerSubcommand(const SubcommandSpec& spec);
/// The table, sorted by name.
std::vector<SubcommandSpec> registeredSubcommands();

/// Path of a file shipped in the repository's config/ folder, e.g.
/// configPath("hexapods/machine-tool.yaml"). Prefers ./config/... when it exists.
std::string configPath(const std::string& relative);

}  // namespace hexapose::apps
