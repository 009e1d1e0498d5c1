// Build-time generation of an FMU's modelDescription.xml and documentation/index.html from the
// model's variable table (the same table, and the same GUID code, that the binary uses).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// modelDescription.xml (FMI 2.0, co-simulation). Validates the table first (throws Error).
/// sourceFiles: the compilation units in the FMU's sources/ folder (relative paths), written
/// as <SourceFiles> of <CoSimulation>; none: no sources/.
std::string modelDescriptionXml(const ModelDescription& md,
                                const std::vector<std::string>& sourceFiles = {});

/// modelDescription.xml of FMI 3.0, co-simulation (DESIGN §19): the same table through its FMI 3.0
/// view (fmi3_view.hpp), arrays whole. Validates the table first (throws Error). Its sources are
/// listed in sources/buildDescription.xml (build/fmu_sources.py --fmi 3), not here.
std::string modelDescriptionXml3(const ModelDescription& md);

/// <UnitDefinitions> of every unit the table uses, with their display units (both versions).
void writeUnits(std::ostream& o, const ModelDescription& md);

/// <LogCategories>: every Category with its description, "fmi2" there read as fmi ("fmi2",
/// "fmi3"), and logAll (both versions).
void writeLogCategories(std::ostream& o, const char* fmi);

/// <DefaultExperiment> of the table (both versions).
void writeDefaultExperiment(std::ostream& o, const ModelDescription& md);

/// The XML declaration and <fmiModelDescription> up to its last attribute, open: fmiVersion,
/// modelName, tokenName ("guid", "instantiationToken") = the table's GUID, description, version,
/// generationTool, variableNamingConvention. The caller adds its own attributes and the ">".
void writeRootStart(std::ostream& o, const ModelDescription& md, const char* fmiVersion,
                    const char* tokenName);

/// ` name="value"`, the value escaped.
std::string xmlAttribute(const char* name, const std::string& value);

/// documentation/index.html: the model's description and its port tables.
std::string documentationHtml(const ModelDescription& md);

/// Escapes &, <, >, " and ' for XML/HTML text and attributes.
std::string xmlEscape(const std::string& s);

/// Shortest text that reads back as exactly x ("%.17g" trimmed).
std::string formatReal(double x);

}  // namespace ff::fmi
