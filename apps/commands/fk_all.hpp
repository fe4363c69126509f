#pragma once
/// `hexapose fk --all`: every real assembly mode for one set of strut lengths
/// (hexapose::allAssemblyModes), written as CSV with each mode's Jacobian conditioning.
#include <string>

namespace hexapose::apps {

/// Loads the geometry, parses `lengths_text` ("l1,...,l6" [m]), enumerates the modes and
/// writes them to `out_path` ('-' is stdout). Returns 0 when at least one mode was found,
/// 1 (reported on stderr) when none was. Throws io::InputError for bad input.
int runFkAll(const std::string& geometry_path, const std::string& lengths_text, const std::string& out_path);

}  // namespace hexapose::apps
