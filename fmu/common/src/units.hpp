// SI units of variables: parsing a unit symbol such as "kg.m2/s2" into the exponents of the
// SI base units that modelDescription.xml's <BaseUnit> element lists, and the display units
// the layer knows.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace ff::fmi {

/// Exponents of kg, m, s, A, K, mol, cd, rad (the order of FMI 2.0 <BaseUnit>).
struct BaseUnitExponents {
  std::array<int, 8> e{};
  bool operator==(const BaseUnitExponents& o) const { return e == o.e; }
};

/// The attribute names of <BaseUnit>, in the order of BaseUnitExponents::e.
const std::array<const char*, 8>& baseUnitNames();

/// Parses "m", "rad/s2", "N.m", "kg.m2", "1" ... : factors joined by '.', at most one '/',
/// each a known symbol with an optional integer exponent. Throws std::invalid_argument naming
/// the unit and the bad part.
BaseUnitExponents parseUnit(const std::string& unit);

struct DisplayUnitDef {
  std::string name;  ///< e.g. "deg"
  double factor;     ///< display value = factor * value + offset
  double offset;
};

/// Display units that exist for a unit (e.g. "deg" for "rad"); empty if none.
std::vector<DisplayUnitDef> knownDisplayUnits(const std::string& unit);

}  // namespace ff::fmi
