// Start values a tool wrote for this FMU into resources/parameters.txt (the robot of
// `freefloat fmus ROBOT.urdf`): read at fmi2Instantiate, checked against the binary's variable
// table, and folded into the GUID, so that the modelDescription.xml written beside it is the
// only one this FMU accepts. The format (text, '\n' line ends, numbers as Python's repr):
//
//   FreeFloat parameters 1
//   model plant
//   table {GUID of the binary's own table, computeGuid}
//   count 2
//   robot.base.mass 140
//   robot.link[1].mass 3.3
//   end 0123456789abcdef        <- FNV-1a 64 of every byte before this line, 16 hex digits
//
// Every named variable must be a Real parameter or input with a start value, named once.
// freefloat's freefloat/robot/fmu_writer.py writes the file and mirrors effectiveGuid().
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// The file's name inside the FMU, as messages give it.
inline const char* parameterFileName() { return "resources/parameters.txt"; }
/// Largest file accepted: a robot of 12 joints needs ~12 kB.
constexpr std::size_t kMaxParameterFileBytes = 1u << 20;

struct ParameterFile {
  std::string text;                                    ///< the whole file
  std::vector<std::pair<unsigned, double>> overrides;  ///< value reference, start value
};

/// Path of resources/parameters.txt from fmi2Instantiate's fmuResourceLocation (a file: URI,
/// percent-decoded), or "" when the location is absent or not a file: URI.
std::string parameterFilePath(const char* resourceLocation);

/// Reads and checks the file against md (whose GUID is tableGuid). Returns false if the file does
/// not exist; throws Error("resources/parameters.txt: line N: ...") if it is unusable.
bool readParameterFile(const std::string& path, const ModelDescription& md,
                       const std::string& tableGuid, ParameterFile& out);

/// The checks of readParameterFile on a file's text (also what the tests and the fuzzer drive).
ParameterFile parseParameterFile(const std::string& text, const ModelDescription& md,
                                 const std::string& tableGuid);

/// The GUID of the table with the file's start values: a hash of the table's GUID and the
/// file's bytes, "{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}" as computeGuid.
std::string effectiveGuid(const std::string& tableGuid, const std::string& fileText);

/// FNV-1a 64 of text from the standard offset basis, 16 lowercase hex digits.
std::string fnv1aHex(const std::string& text);

}  // namespace ff::fmi
