// What fmu_runner (FMI 2.0) and fmu_runner3 (FMI 3.0) share, independent of the FMI version:
// loading the binary and its symbols, the profile's line loop, the replay checks (FMU state at
// the middle row, reset), writing OUTPUT and the command line. Each runner supplies its own
// Api, Profile directives and a Run class for one instance; the checks here call only Run's
// members:
//   Run(api, profile, name)       instantiate (throws when it fails)
//   initialize()                  start values, enter and exit initialization mode
//   play(from, to)                rows [from, to) (and the final outputs when to is the end)
//   takeState() -> bytes          get, serialize and free the FMU state
//   restoreState(bytes)           deserialize, set and free it
//   terminate(), reset()          the calls, checked
//   stepRefused()                 doStep at t = 0 returns Error (the state machine check)
//   exitInitRefused()             exitInitializationMode returns Error
#pragma once

#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

namespace runner {

/// Warnings and errors the FMU logged (each runner's logger counts them).
inline int warnings = 0;

using Lines = std::vector<std::vector<double>>;

inline void* openLibrary(const std::string& path) {
#ifdef _WIN32
  void* lib = LoadLibraryA(path.c_str());
  if (!lib)
    throw std::runtime_error("LoadLibrary(" + path + ") failed: error " +
                             std::to_string(GetLastError()));
#else
  void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib) throw std::runtime_error(std::string("dlopen: ") + dlerror());
#endif
  return lib;
}

template <class F>
void bind(void* lib, const char* name, F*& f) {
#ifdef _WIN32
  // Through void (*)(), which GCC lets match any function type (-Wcast-function-type).
  f = reinterpret_cast<F*>(
      reinterpret_cast<void (*)()>(GetProcAddress(static_cast<HMODULE>(lib), name)));
#else
  f = reinterpret_cast<F*>(dlsym(lib, name));
#endif
  if (!f) throw std::runtime_error(std::string("the binary does not export ") + name);
}

/// Each non-blank line of the profile at path: directive(key, rest of the line) returns false
/// for an unknown key. Throws naming the file and line for an unknown key or a bad value.
inline void readDirectives(
    const std::string& path,
    const std::function<bool(const std::string&, std::istringstream&)>& directive) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string text;
  for (int lineNo = 1; std::getline(in, text); ++lineNo) {
    std::istringstream line(text);
    std::string key;
    if (!(line >> key)) continue;
    if (!directive(key, line))
      throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": unknown '" + key + "'");
    if (line.fail()) throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": bad line");
  }
}

/// One row of n input values.
inline std::vector<double> readRow(std::istringstream& line, std::size_t n) {
  std::vector<double> row(n);
  for (auto& x : row) line >> x;
  return row;
}

inline void expect(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("check failed: " + what);
}

/// x equals y from row offset on, bit for bit.
inline bool same(const Lines& x, const Lines& y, std::size_t offset) {
  for (std::size_t k = 0; k < x.size(); ++k)
    if (std::memcmp(x[k].data(), y[offset + k].data(), x[k].size() * sizeof(double)) != 0)
      return false;
  return true;
}

inline void writeLines(const std::string& output, const Lines& lines) {
  std::FILE* f = std::fopen(output.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + output);
  for (const auto& y : lines) {
    for (std::size_t i = 0; i < y.size(); ++i) std::fprintf(f, i ? " %.17g" : "%.17g", y[i]);
    std::fputc('\n', f);
  }
  std::fclose(f);
}

/// The standard's state machine: these calls are errors in these states; fmi names the
/// version's prefix ("fmi2", "fmi3") in the messages.
template <class Run, class Api, class Profile>
void checkStateMachine(const Api& a, const Profile& p, const std::string& fmi) {
  const int before = warnings;
  {
    Run r(a, p, "order1");
    expect(r.stepRefused(), "doStep before initialization");
  }
  {
    Run r(a, p, "order2");
    expect(r.exitInitRefused(), "exitInitializationMode before enter");
  }
  {
    Run r(a, p, "order3");
    r.initialize();
    r.terminate();
    expect(r.stepRefused(), "doStep after " + fmi + "Terminate");
  }
  warnings = before;  // the three refusals are logged as errors, as they should be
}

/// The whole run: the state machine, the profile played once (written to output), its second
/// half replayed from the serialized state of the middle row in a second instance, and its
/// first rows replayed after reset, both bit for bit.
template <class Run, class Api, class Profile>
int runAll(const Api& a, const Profile& p, const std::string& output, const std::string& fmi) {
  checkStateMachine<Run>(a, p, fmi);

  const std::size_t n = p.rows.size(), mid = n / 2;
  Run main(a, p, "main");
  main.initialize();
  Lines lines = main.play(0, mid);
  const auto bytes = main.takeState();
  const Lines second = main.play(mid, n);
  lines.insert(lines.end(), second.begin(), second.end());

  Run restored(a, p, "restored");
  restored.initialize();
  restored.restoreState(bytes);
  expect(same(restored.play(mid, n), lines, mid),
         "outputs after deserializing the state of row " + std::to_string(mid));

  main.terminate();
  main.reset();
  main.initialize();
  expect(same(main.play(0, mid < 20 ? mid : 20), lines, 0), "outputs after " + fmi + "Reset");

  writeLines(output, lines);
  std::printf("rows %zu, state of row %zu: %zu bytes, state machine, serialize, reset: ok\n", n,
              mid, bytes.size());
  std::printf("warnings %d\n", warnings);
  return 0;
}

/// The command line BINARY PROFILE OUTPUT: run(binary, profile, output), its exception a
/// message on stderr and exit status 1, a wrong command line status 2.
inline int runMain(
    int argc, char** argv, const char* name,
    const std::function<int(const std::string&, const std::string&, const std::string&)>& run) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s BINARY PROFILE OUTPUT\n", argv[0]);
    return 2;
  }
  try {
    return run(argv[1], argv[2], argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s: %s\n", name, argv[1], e.what());
    return 1;
  }
}

}  // namespace runner
