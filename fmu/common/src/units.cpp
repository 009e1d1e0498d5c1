#include "units.hpp"

#include <cctype>
#include <map>
#include <stdexcept>

namespace ff::fmi {
namespace {

using E = BaseUnitExponents;

// Symbols a unit may be built of, with their base-unit exponents (kg, m, s, A, K, mol, cd, rad).
const std::map<std::string, E>& symbols() {
  static const std::map<std::string, E> table = {
      {"kg", E{{1, 0, 0, 0, 0, 0, 0, 0}}},
      {"m", E{{0, 1, 0, 0, 0, 0, 0, 0}}},
      {"s", E{{0, 0, 1, 0, 0, 0, 0, 0}}},
      {"A", E{{0, 0, 0, 1, 0, 0, 0, 0}}},
      {"K", E{{0, 0, 0, 0, 1, 0, 0, 0}}},
      {"mol", E{{0, 0, 0, 0, 0, 1, 0, 0}}},
      {"cd", E{{0, 0, 0, 0, 0, 0, 1, 0}}},
      {"rad", E{{0, 0, 0, 0, 0, 0, 0, 1}}},
      {"N", E{{1, 1, -2, 0, 0, 0, 0, 0}}},
      {"J", E{{1, 2, -2, 0, 0, 0, 0, 0}}},
      {"W", E{{1, 2, -3, 0, 0, 0, 0, 0}}},
      {"Pa", E{{1, -1, -2, 0, 0, 0, 0, 0}}},
      {"Hz", E{{0, 0, -1, 0, 0, 0, 0, 0}}},
      {"V", E{{1, 2, -3, -1, 0, 0, 0, 0}}},
      {"1", E{}},
  };
  return table;
}

// One factor such as "m2" or "s-1": symbol letters, then an optional signed integer exponent.
void addFactor(const std::string& unit, const std::string& factor, int sign, E& out) {
  std::size_t k = 0;
  while (k < factor.size() && std::isalpha(static_cast<unsigned char>(factor[k]))) ++k;
  std::string symbol = factor.substr(0, k);
  std::string exponent = factor.substr(k);
  if (symbol.empty() && factor == "1") {
    symbol = "1";
    exponent.clear();
  }
  const auto it = symbols().find(symbol);
  if (it == symbols().end())
    throw std::invalid_argument("unit '" + unit + "': unknown symbol '" + factor + "'");
  int power = 1;
  if (!exponent.empty()) {
    std::size_t used = 0;
    try {
      power = std::stoi(exponent, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != exponent.size() || power == 0)
      throw std::invalid_argument("unit '" + unit + "': bad exponent in '" + factor + "'");
  }
  for (std::size_t b = 0; b < out.e.size(); ++b) out.e[b] += sign * power * it->second.e[b];
}

void addProduct(const std::string& unit, const std::string& product, int sign, E& out) {
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = product.find('.', start);
    const std::string factor = product.substr(start, dot == std::string::npos ? dot : dot - start);
    if (factor.empty()) throw std::invalid_argument("unit '" + unit + "': empty factor");
    addFactor(unit, factor, sign, out);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
}

}  // namespace

const std::array<const char*, 8>& baseUnitNames() {
  static const std::array<const char*, 8> names = {"kg", "m", "s", "A", "K", "mol", "cd", "rad"};
  return names;
}

BaseUnitExponents parseUnit(const std::string& unit) {
  if (unit.empty()) throw std::invalid_argument("unit: empty unit symbol");
  E out;
  const std::size_t slash = unit.find('/');
  if (slash != std::string::npos && unit.find('/', slash + 1) != std::string::npos)
    throw std::invalid_argument("unit '" + unit + "': more than one '/'");
  addProduct(unit, unit.substr(0, slash), +1, out);
  if (slash != std::string::npos) addProduct(unit, unit.substr(slash + 1), -1, out);
  return out;
}

std::vector<DisplayUnitDef> knownDisplayUnits(const std::string& unit) {
  constexpr double kDegPerRad = 57.295779513082323;  // 180 / pi
  if (unit == "rad") return {{"deg", kDegPerRad, 0.0}};
  if (unit == "rad/s") return {{"deg/s", kDegPerRad, 0.0}};
  if (unit == "rad/s2") return {{"deg/s2", kDegPerRad, 0.0}};
  return {};
}

}  // namespace ff::fmi
