// What the fuzzer needs of an FMU's modelDescription.xml (read with expat): the GUID, the
// model identifier and every scalar variable with its value reference, type, causality,
// variability, effective initial and start value.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace ff::fuzz {

enum class VarType { Real, Integer, Boolean, Enumeration, String };

struct ScalarVariable {
  std::string name;
  unsigned vr = 0;
  VarType type = VarType::Real;
  std::string causality = "local";
  std::string variability = "continuous";
  std::string initial;  ///< effective: the attribute, else the FMI 2.0 default (table 2.2.7)
  bool hasStart = false;
  double start = 0.0;  ///< Real, Integer, Enumeration (as a number), Boolean (0/1)
  int enumItems = 0;   ///< Enumeration: number of items of its declared type (values 1..n)
};

struct ModelDescription {
  std::string guid;
  std::string modelIdentifier;
  std::vector<ScalarVariable> variables;
};

/// Parses <dir>/modelDescription.xml; throws std::runtime_error naming the file and problem.
ModelDescription readModelDescription(const std::string& dir);

}  // namespace ff::fuzz
