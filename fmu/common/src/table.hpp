// Layer-internal view of a ModelDescription: the FMI 2.0 rules it must obey, the resolved
// `initial` attribute, feedthrough resolution and the deterministic GUID. Used by the runtime
// (fmi2Functions.cpp) and by the generator, so the two can never disagree.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "freefloat/fmi/model.hpp"

namespace ff::fmi {

/// Log categories (modelDescription.xml <LogCategories>); "logAll" switches all of them.
enum class Category { Events, Warning, Discard, Error, Fatal, Count };
const char* categoryName(Category c);
const char* categoryDescription(Category c);

/// The `initial` attribute in force: the explicit one, else the FMI 2.0 default for the
/// causality/variability pair (section 2.2.7). Default is returned for inputs and the
/// independent variable, which have no `initial`.
Initial effectiveInitial(const Variable& v);

/// True when the FMI 2.0 rules require a start value (initial exact/approx, or an input).
bool requiresStart(const Variable& v);

/// Throws Error naming the model and the variable if the table breaks an FMI 2.0 rule
/// (causality/variability/initial combinations, start values, units, names, offsets,
/// feedthrough names, enumeration types).
void validateDescription(const ModelDescription& md);

/// Value references of the scalars a feedthrough name stands for: the scalar itself or all
/// elements name[1..N] of an array. Empty if the name is unknown.
std::vector<unsigned> resolveName(const ModelDescription& md, const std::string& name);

/// Per variable (by value reference): the sorted value references of the inputs it depends on
/// directly (from ModelDescription::feedthrough). Empty for every non-output.
std::vector<std::vector<unsigned>> outputDependencies(const ModelDescription& md);

/// Canonical text of everything in the table (the GUID is a hash of it).
std::string canonicalForm(const ModelDescription& md);

/// "{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}": 128 bits of two FNV-1a hashes of canonicalForm.
std::string computeGuid(const ModelDescription& md);
/// The same 128 bits of any text (computeGuid(md) = guidOfText(canonicalForm(md))).
std::string guidOfText(const std::string& text);
/// FNV-1a, 64 bit, over the bytes of s, from the given offset basis.
std::uint64_t fnv1a(const std::string& s, std::uint64_t hash);

const char* toString(Causality c);
const char* toString(Variability v);
const char* toString(Initial i);
const char* toString(Type t);

}  // namespace ff::fmi
