// What the FMI 2.0 and FMI 3.0 fuzzers' modelDescription.xml readers (model_description.cpp,
// fmi3_model.cpp) share: the file's text, expat run over it with a handler's start and end, and
// an attribute looked up by name. Each reader keeps its own handler and messages.
#pragma once

#include <expat.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace ff::fuzz::xml {

/// The value of attribute name among expat's atts (NULL-terminated pairs), or nullptr.
inline const char* attribute(const char** atts, const char* name) {
  for (int i = 0; atts[i]; i += 2)
    if (std::strcmp(atts[i], name) == 0) return atts[i + 1];
  return nullptr;
}

/// The text of the file at path into text; false when it cannot be read.
inline bool readFile(const std::string& path, std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream s;
  s << in.rdbuf();
  text = s.str();
  return true;
}

/// Parses text, calling handler.start(element, atts) and handler.end(element); on a parse error
/// false with expat's message and the line it stopped at.
template <class Handler>
bool parse(const std::string& text, Handler& handler, std::string& error, unsigned long& line) {
  XML_Parser x = XML_ParserCreate(nullptr);
  XML_SetUserData(x, &handler);
  XML_SetElementHandler(
      x,
      [](void* u, const XML_Char* el, const XML_Char** atts) {
        static_cast<Handler*>(u)->start(el, atts);
      },
      [](void* u, const XML_Char* el) { static_cast<Handler*>(u)->end(el); });
  const bool ok = XML_Parse(x, text.data(), static_cast<int>(text.size()), 1) == XML_STATUS_OK;
  error = ok ? "" : XML_ErrorString(XML_GetErrorCode(x));
  line = static_cast<unsigned long>(XML_GetCurrentLineNumber(x));
  XML_ParserFree(x);
  return ok;
}

}  // namespace ff::fuzz::xml
