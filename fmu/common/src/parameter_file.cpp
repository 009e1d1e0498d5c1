#include "parameter_file.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

#include "table.hpp"

namespace ff::fmi {
namespace {

[[noreturn]] void bad(const std::string& what) {
  throw Error(std::string(parameterFileName()) + ": " + what);
}

[[noreturn]] void badLine(std::size_t line, const std::string& what) {
  bad("line " + std::to_string(line) + ": " + what);
}

/// A line for messages: at most 60 characters, non-printable bytes as '?'.
std::string shown(const std::string& s) {
  std::string out;
  for (char ch : s.substr(0, 60)) out += (ch >= 0x20 && ch < 0x7f) ? ch : '?';
  return out + (s.size() > 60 ? "..." : "");
}

int hexDigit(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
  if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
  return -1;
}

/// Reads the lines one by one; every line must end with '\n' (a truncated file fails here).
class Lines {
 public:
  explicit Lines(const std::string& text) : text_(text) {}
  std::size_t number() const { return number_; }
  std::size_t offset() const { return pos_; }
  std::string next(const char* expected) {
    const std::size_t end = text_.find('\n', pos_);
    ++number_;
    if (end == std::string::npos)
      badLine(number_, std::string("expected ") + expected + ", the file ends (truncated?)");
    std::string line = text_.substr(pos_, end - pos_);
    for (char ch : line)
      if (ch == '\r' || ch == '\0') badLine(number_, "contains a carriage return or NUL byte");
    pos_ = end + 1;
    return line;
  }
  /// "key value": the value, or an error naming what was expected.
  std::string field(const std::string& key) {
    const std::string line = next(("'" + key + " ...'").c_str());
    if (line.compare(0, key.size() + 1, key + " ") != 0)
      badLine(number_, "expected '" + key + " ...', got '" + shown(line) + "'");
    return line.substr(key.size() + 1);
  }
  bool atEnd() const { return pos_ == text_.size(); }
  /// True if the next line starts with `prefix` (nothing is consumed).
  bool nextStartsWith(const std::string& prefix) const {
    return text_.compare(pos_, prefix.size(), prefix) == 0;
  }

 private:
  const std::string& text_;
  std::size_t pos_ = 0, number_ = 0;
};

/// What a file may set: a Real parameter's start value, or a Real input's (the value the FMU
/// computes with until an importer sets the input: a controller's rest pose), or an Integer
/// parameter's (a robot's tree: robot.joint[i].parent, robot.ee.joint).
bool settableStart(const Variable& v) {
  if (!v.hasStart) return false;
  if (v.type == Type::Integer) return v.causality == Causality::Parameter;
  return v.type == Type::Real &&
         (v.causality == Causality::Parameter || v.causality == Causality::Input);
}

std::size_t settableParameters(const ModelDescription& md) {
  std::size_t n = 0;
  for (const auto& v : md.variables) n += settableStart(v);
  return n;
}

std::size_t parseCount(std::size_t line, const std::string& text, std::size_t limit,
                       const std::string& model) {
  std::size_t n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || text[0] == '+')
    badLine(line, "count '" + shown(text) + "' is not a non-negative integer");
  if (n > limit)
    badLine(line, "count " + text + " exceeds the " + std::to_string(limit) +
                      " Real and Integer parameters and Real inputs of model '" + model + "'");
  return n;
}

/// The value of a 'joints n' line: a count from 1 to kMaxJointsLine (larger is refused before
/// anything else is read: a file claiming a huge arm).
int parseJoints(std::size_t line, const std::string& text) {
  constexpr int kMaxJointsLine = 64;
  int n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || text[0] == '+' ||
      n < 1 || n > kMaxJointsLine)
    badLine(line, "joints '" + shown(text) + "' is not a joint count from 1 to " +
                      std::to_string(kMaxJointsLine));
  return n;
}

std::pair<unsigned, double> parseOverride(std::size_t line, const std::string& text,
                                          const ModelDescription& md) {
  const std::size_t space = text.rfind(' ');
  if (space == std::string::npos) badLine(line, "expected 'name value', got '" + shown(text) + "'");
  const std::string name = text.substr(0, space), number = text.substr(space + 1);
  const Variable* v = nullptr;
  try {
    v = &md.find(name);
  } catch (const std::out_of_range&) {
    badLine(line, "model '" + md.modelName + "' has no variable '" + shown(name) + "'");
  }
  if (!settableStart(*v))
    badLine(line, "'" + name +
                      "' is not a Real parameter or input, nor an Integer parameter, with a start "
                      "value");
  if (v->type == Type::Integer) {  // an integer literal: '-1', '12'; not '1.0', '+1', '1e1'
    int k = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), k);
    if (ec != std::errc() || end != number.data() + number.size() || number.empty())
      badLine(line,
              "value '" + shown(number) + "' of Integer '" + name + "' is not an integer literal");
    return {v->valueReference, static_cast<double>(k)};
  }
  double x = 0;
  const auto [end, ec] =
      std::from_chars(number.data(), number.data() + number.size(), x, std::chars_format::general);
  if (ec != std::errc() || end != number.data() + number.size() || !std::isfinite(x))
    badLine(line, "value '" + shown(number) + "' of '" + name + "' is not a finite number");
  return {v->valueReference, x};
}

}  // namespace

std::string fnv1aHex(const std::string& text) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(fnv1a(text, 0xcbf29ce484222325ULL)));
  return buf;
}

std::string effectiveGuid(const std::string& tableGuid, const std::string& fileText) {
  return guidOfText("FreeFloat parameters GUID 1\n" + tableGuid + "\n" + fileText);
}

std::string parameterFilePath(const char* location) {
  if (!location) return "";
  std::string uri = location;
  if (uri.compare(0, 5, "file:") != 0) return "";
  uri = uri.substr(5);
  if (uri.compare(0, 11, "//localhost") == 0)
    uri = uri.substr(11);
  else if (uri.compare(0, 2, "//") == 0)
    uri = uri.substr(2);  // file:///p -> /p
  std::string path;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    const int hi = i + 2 < uri.size() ? hexDigit(uri[i + 1]) : -1;
    const int lo = i + 2 < uri.size() ? hexDigit(uri[i + 2]) : -1;
    if (uri[i] == '%' && hi >= 0 && lo >= 0) {
      path += static_cast<char>(hi * 16 + lo);
      i += 2;
    } else {
      path += uri[i];
    }
  }
#ifdef _WIN32
  if (path.size() > 2 && path[0] == '/' && path[2] == ':') path.erase(0, 1);  // /C:/x -> C:/x
#endif
  if (!path.empty() && path.back() != '/') path += '/';
  return path + "parameters.txt";
}

std::string parameterFilePathInFolder(const char* resourcePath) {
  if (!resourcePath || !*resourcePath) return "";
  std::string path = resourcePath;
  if (path.back() != '/' && path.back() != '\\') path += '/';
  return path + "parameters.txt";
}

int parameterFileJoints(const std::string& text) {
  Lines lines(text);
  if (const std::string head = lines.next("the header"); head != "FreeFloat parameters 1")
    badLine(1, "not a FreeFloat parameter file (first line '" + shown(head) + "')");
  lines.field("model");
  if (!lines.nextStartsWith("joints ")) return 0;
  return parseJoints(3, lines.field("joints"));
}

ParameterFile parseParameterFile(const std::string& text, const ModelDescription& md,
                                 const std::string& tableGuid) {
  Lines lines(text);
  if (const std::string head = lines.next("the header"); head != "FreeFloat parameters 1")
    badLine(1, "not a FreeFloat parameter file (first line '" + shown(head) + "')");
  if (const std::string model = lines.field("model"); model != md.modelName)
    badLine(2, "written for model '" + shown(model) + "', this is '" + md.modelName + "'");
  if (lines.nextStartsWith("joints ")) {
    const int joints = parseJoints(3, lines.field("joints"));
    if (md.joints == 0)
      badLine(3, "joints " + std::to_string(joints) + " for model '" + md.modelName +
                     "', which has no robot");
    if (joints != md.joints)
      badLine(3,
              "joints " + std::to_string(joints) + ", the table has " + std::to_string(md.joints));
  }  // without the line: the build's own table (the table GUID below tells them apart)
  const std::size_t at = lines.number() + 1;
  if (const std::string table = lines.field("table"); table != tableGuid)
    badLine(at, "written for another build of '" + md.modelName + "' (table " + shown(table) +
                    ", this binary's " + tableGuid + ")");
  const std::size_t n =
      parseCount(at + 1, lines.field("count"), settableParameters(md), md.modelName);
  ParameterFile out;
  out.text = text;
  std::set<unsigned> seen;
  for (std::size_t k = 0; k < n; ++k) {
    const std::string line = lines.next("a 'name value' line");
    const auto entry = parseOverride(lines.number(), line, md);
    if (!seen.insert(entry.first).second)
      badLine(lines.number(), "'" + md.variables[entry.first].name + "' is given twice");
    out.overrides.push_back(entry);
  }
  const std::size_t bodyEnd = lines.offset();
  const std::string sum = lines.field("end");
  if (sum != fnv1aHex(text.substr(0, bodyEnd)))
    badLine(lines.number(), "checksum " + shown(sum) + " does not match the file's " +
                                fnv1aHex(text.substr(0, bodyEnd)) + " (altered or corrupt)");
  if (!lines.atEnd()) badLine(lines.number() + 1, "text after the 'end' line");
  return out;
}

bool readParameterText(const std::string& path, std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  text.clear();
  char buf[4096];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) {
    text.append(buf, got);
    if (text.size() > kMaxParameterFileBytes) {
      std::fclose(f);
      bad("larger than " + std::to_string(kMaxParameterFileBytes) + " bytes");
    }
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) bad("cannot be read");
  return true;
}

}  // namespace ff::fmi
