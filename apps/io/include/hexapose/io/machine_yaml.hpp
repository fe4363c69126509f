#pragma once
/// machine.yaml (docs/formats.md): one fusion::MachineModel, every parameter with its 1-sigma
/// and unit, as `hexapose commission` writes it and `hexapose estimate --machine` reads it.
#include <string>

#include "hexapose/fusion/machine_model.hpp"

namespace hexapose::io {

/// Reads a machine file; unknown, missing or non-finite keys throw InputError naming the
/// file, line and key path. The result is MachineModel::isValid and its source is `path`.
fusion::MachineModel loadMachine(const std::string& path);

/// Writes `model` to `path` with a header comment (`comment`, one or more lines).
void saveMachine(const std::string& path, const fusion::MachineModel& model, const std::string& comment);

}  // namespace hexapose::io
