// What fmi2Instantiate and fmi3Instantiate* share before they make an instance: the variable
// table the start values of resources/parameters.txt pick (a robot of `freefloat fmus`; its
// 'joints' line picks the table, the arm's joint count, before anything else is read), those
// start values entered into the table and its GUID, and the check of the GUID the importer
// passes. Each throws Error with the message the instantiation function logs.
#pragma once

#include <string>

#include "freefloat/fmi/model.hpp"
#include "freefloat/fmi/registration.hpp"
#include "parameter_file.hpp"

namespace ff::fmi {

/// The parameter file at path (empty: none) and the table it picks.
struct TableChoice {
  const detail::CheckedTable* table = nullptr;
  bool hasFile = false;
  std::string text;  ///< the file's text
};

/// The table for the parameter file at path (none: the default table), checked.
inline TableChoice chooseTable(const std::string& path) {
  TableChoice c;
  c.hasFile = !path.empty() && readParameterText(path, c.text);
  const int joints = c.hasFile ? parameterFileJoints(c.text) : 0;
  // The one range check of the count (detail::Tables::find), with the file's line in front.
  const detail::Tables& tables = detail::tables();
  c.table = tables.find(joints);
  if (!c.table)
    throw Error(std::string(parameterFileName()) + ": line 3: joints " + std::to_string(joints) +
                ": " + tables.rangeText());
  if (!c.table->problem.empty()) throw Error("invalid variable table: " + c.table->problem);
  return c;
}

/// The file's start values into effective (the table as the binary serves it); the GUID guid
/// with the file's text entered (guid as it is without a file).
inline std::string applyParameterFile(const TableChoice& c, ModelDescription& effective,
                                      std::string guid) {
  if (!c.hasFile) return guid;
  const ParameterFile file = parseParameterFile(c.text, c.table->md, c.table->guid);
  for (const auto& [vr, start] : file.overrides) effective.variables[vr].start = start;
  return effectiveGuid(guid, file.text);
}

/// The importer's GUID (what: "GUID", "instantiationToken") is guid, or Error naming both.
inline void checkGuid(const TableChoice& c, const char* what, const char* given,
                      const std::string& guid) {
  if (given && guid == given) return;
  throw Error(std::string(what) + " '" + std::string(given ? given : "(null)") +
              "' does not match this binary of model '" + c.table->md.modelName + "' (" + guid +
              (c.hasFile ? std::string(" with its ") + parameterFileName()
                         : std::string(", no ") + parameterFileName()) +
              "): the modelDescription.xml belongs to another build or robot");
}

}  // namespace ff::fmi
