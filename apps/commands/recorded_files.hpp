#pragma once
/// The recorded run that `estimate` and `commission` both read: the IMU, encoder and commanded
/// length files, sampled at the same times (docs/formats.md sections 3 and 4), and the
/// geometry of the hexapod they were recorded on. One set of flags for both commands.
#include <CLI/CLI.hpp>
#include <string>

#include "subcommand.hpp"

namespace hexapose::apps {

struct RecordedFiles {
  std::string imu, encoders, commanded;  ///< CSV paths (--imu, --encoders, --commanded)
  std::string geometry = configPath("hexapods/machine-tool.yaml");
};

/// Adds --imu, --encoders, --commanded and --geometry to `sub`, stored in `files`.
void addRecordedFileFlags(CLI::App& sub, RecordedFiles* files);

}  // namespace hexapose::apps
