// Start values a tool wrote for this FMU into resources/parameters.txt (the robot of
// `freefloat fmus ROBOT.urdf`): read at fmi2Instantiate, checked against the binary's variable
// table, and folded into the GUID, so that the modelDescription.xml written beside it is the
// only one this FMU accepts. The format (text, '\n' line ends, numbers as Python's repr):
//
//   FreeFloat parameters 1
//   model plant
//   joints 6                    <- optional: the robot's joint count (absent: the build's 7)
//   table {GUID of the binary's table for that joint count, computeGuid}
//   count 3
//   robot.base.mass 140
//   robot.link[1].mass 3.3
//   robot.joint[5].parent 0     <- an Integer parameter: an integer literal
//   end 0123456789abcdef        <- FNV-1a 64 of every byte before this line, 16 hex digits
//
// Every named variable must be a Real parameter or input, or an Integer parameter, with a start
// value, named once.
// freefloat's freefloat/robot/fmu_writer.py writes the file and mirrors effectiveGuid().
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// The file's name inside the FMU, as messages give it.
inline const char* parameterFileName() { return "resources/parameters.txt"; }
/// Largest file accepted: a robot of 24 joints needs ~25 kB.
constexpr std::size_t kMaxParameterFileBytes = 1u << 20;

struct ParameterFile {
  std::string text;                                    ///< the whole file
  std::vector<std::pair<unsigned, double>> overrides;  ///< value reference, start value
};

/// Path of resources/parameters.txt from fmi2Instantiate's fmuResourceLocation (a file: URI,
/// percent-decoded), or "" when the location is absent or not a file: URI.
std::string parameterFilePath(const char* resourceLocation);
/// The same from fmi3Instantiate*'s resourcePath (a folder path, FMI 3.0), "" when absent.
std::string parameterFilePathInFolder(const char* resourcePath);

/// Reads the file's text. Returns false if the file does not exist; throws
/// Error("resources/parameters.txt: ...") if it cannot be read or is too large.
bool readParameterText(const std::string& path, std::string& text);

/// The joint count of the file's 'joints' line, 0 if it has none (only lines 1 to 3 are read;
/// throws Error naming the line if they are not a parameter file's or the count is not one).
int parameterFileJoints(const std::string& text);

/// Checks the file's text against md (the table for the file's joint count, whose GUID is
/// tableGuid) and returns its start values; throws Error("resources/parameters.txt: line N: ...").
ParameterFile parseParameterFile(const std::string& text, const ModelDescription& md,
                                 const std::string& tableGuid);

/// The GUID of the table with the file's start values: a hash of the table's GUID and the
/// file's bytes, "{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}" as computeGuid.
std::string effectiveGuid(const std::string& tableGuid, const std::string& fileText);

/// FNV-1a 64 of text from the standard offset basis, 16 lowercase hex digits.
std::string fnv1aHex(const std::string& text);

}  // namespace ff::fmi
