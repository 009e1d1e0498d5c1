// documentation/index.html: the port tables of an FMU, generated from its variable table.
// Consecutive array elements name[1..N] with the same attributes are shown as one row.
#include <sstream>

#include "generator.hpp"
#include "table.hpp"

namespace ff::fmi {
namespace {

struct Row {
  std::string name;
  const Variable* first;
  std::vector<const Variable*> elements;
  long firstIndex;  ///< k of the first element name[k]; 0 for a scalar
};

long arrayIndex(const std::string& name) {
  if (name.empty() || name.back() != ']') return 0;
  const std::size_t open = name.rfind('[');
  if (open == std::string::npos) return 0;
  const std::string digits = name.substr(open + 1, name.size() - open - 2);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return 0;
  return std::stol(digits);
}

std::string arrayBase(const std::string& name) {
  if (name.empty() || name.back() != ']') return name;
  const std::size_t open = name.rfind('[');
  return open == std::string::npos ? name : name.substr(0, open);
}

bool sameRow(const Row& row, const Variable& v) {
  const Variable& f = *row.first;
  return row.firstIndex > 0 && arrayBase(v.name) == arrayBase(f.name) && v.type == f.type &&
         v.causality == f.causality && v.variability == f.variability && v.unit == f.unit &&
         v.displayUnit == f.displayUnit && v.description == f.description &&
         arrayIndex(v.name) == row.firstIndex + static_cast<long>(row.elements.size());
}

std::vector<Row> rows(const ModelDescription& md, Causality c) {
  std::vector<Row> out;
  for (const auto& v : md.variables) {
    if (v.causality != c) continue;
    if (!out.empty() && sameRow(out.back(), v)) {
      out.back().elements.push_back(&v);
      continue;
    }
    out.push_back({v.name, &v, {&v}, arrayIndex(v.name)});
  }
  for (auto& r : out)
    if (r.elements.size() > 1)
      r.name = arrayBase(r.first->name) + "[" + std::to_string(r.firstIndex) + ".." +
               std::to_string(r.firstIndex + static_cast<long>(r.elements.size()) - 1) + "]";
  return out;
}

std::string startText(const Row& r, const ModelDescription& md) {
  if (!r.first->hasStart) return "";
  std::string s;
  for (const Variable* v : r.elements) {
    if (!s.empty()) s += ", ";
    if (v->type == Type::Real) {
      s += formatReal(v->start);
    } else if (v->type == Type::Enumeration) {
      for (const auto& e : md.enumTypes)
        if (e.name == v->enumType) s += e.items.at(static_cast<std::size_t>(v->start) - 1).name;
    } else if (v->type == Type::Boolean) {
      s += v->start != 0 ? "true" : "false";
    } else {
      s += std::to_string(static_cast<long long>(v->start));
    }
  }
  return s;
}

void table(std::ostream& o, const ModelDescription& md, Causality c, const char* title) {
  const auto rs = rows(md, c);
  if (rs.empty()) return;
  o << "<h2>" << title
    << "</h2>\n<table>\n<tr><th>name</th><th>value reference</th>"
       "<th>type</th><th>variability</th><th>unit</th><th>start</th><th>description</th></tr>\n";
  for (const auto& r : rs) {
    const Variable& f = *r.first;
    std::string vr = std::to_string(f.valueReference);
    if (r.elements.size() > 1) vr += ".." + std::to_string(r.elements.back()->valueReference);
    std::string type = toString(f.type);
    if (f.type == Type::Enumeration) type += " (" + f.enumType + ")";
    std::string unit = f.unit;
    if (!f.displayUnit.empty()) unit += " (shown in " + f.displayUnit + ")";
    o << "<tr><td><code>" << xmlEscape(r.name) << "</code></td><td>" << vr << "</td><td>"
      << xmlEscape(type) << "</td><td>" << toString(f.variability) << "</td><td>" << xmlEscape(unit)
      << "</td><td>" << xmlEscape(startText(r, md)) << "</td><td>" << xmlEscape(f.description)
      << "</td></tr>\n";
  }
  o << "</table>\n";
}

void enumerations(std::ostream& o, const ModelDescription& md) {
  for (const auto& t : md.enumTypes) {
    o << "<h2>Enumeration " << xmlEscape(t.name) << "</h2>\n<p>" << xmlEscape(t.description)
      << "</p>\n<table>\n<tr><th>value</th><th>item</th><th>description</th></tr>\n";
    for (std::size_t k = 0; k < t.items.size(); ++k)
      o << "<tr><td>" << k + 1 << "</td><td><code>" << xmlEscape(t.items[k].name)
        << "</code></td><td>" << xmlEscape(t.items[k].description) << "</td></tr>\n";
    o << "</table>\n";
  }
}

void feedthrough(std::ostream& o, const ModelDescription& md) {
  o << "<h2>Direct feedthrough</h2>\n";
  if (md.feedthrough.empty()) {
    o << "<p>No output depends directly on an input.</p>\n";
    return;
  }
  o << "<ul>\n";
  for (const auto& f : md.feedthrough) {
    o << "<li><code>" << xmlEscape(f.output) << "</code> depends on";
    for (const auto& in : f.inputs) o << " <code>" << xmlEscape(in) << "</code>";
    o << "</li>\n";
  }
  o << "</ul>\n";
}

}  // namespace

std::string documentationHtml(const ModelDescription& md) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
    << xmlEscape(md.modelName) << "</title>\n<style>body{font-family:sans-serif;max-width:70em}"
    << "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 6px;"
    << "text-align:left;vertical-align:top}</style>\n</head>\n<body>\n<h1>"
    << xmlEscape(md.modelName) << " " << xmlEscape(md.version) << "</h1>\n<p>"
    << xmlEscape(md.description) << "</p>\n<p>FMI 2.0 co-simulation FMU, GUID <code>"
    << computeGuid(md) << "</code>. Units are SI. Generated by FreeFloat from the model's "
    << "variable table, like modelDescription.xml.</p>\n";
  table(o, md, Causality::Input, "Inputs");
  table(o, md, Causality::Output, "Outputs");
  table(o, md, Causality::Parameter, "Parameters");
  table(o, md, Causality::CalculatedParameter, "Calculated parameters");
  table(o, md, Causality::Local, "Local variables");
  feedthrough(o, md);
  enumerations(o, md);
  o << "</body>\n</html>\n";
  return o.str();
}

}  // namespace ff::fmi
