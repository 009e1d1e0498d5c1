// fmu_runner: runs one FMU binary alone through a fixed input profile and checks what a
// Windows importer relies on. Built for the host (dlopen) and with MinGW-w64 (LoadLibrary), so
// that the linux64 and the win64 binary of an FMU run under the same driver, the latter under
// Wine.
//
//   fmu_runner BINARY PROFILE OUTPUT
//
// PROFILE (written by tests/py/test_win64_wine.py), one directive a line:
//   guid G                  the FMU's GUID
//   step H                  communication step size (s)
//   real VR X / integer VR N   start values set before initialization
//   inputs N VR...          the input value references of each row
//   outputs M VR...         the output value references written to OUTPUT
//   row X...                one communication point: its N input values
// Per row k: set the inputs, get the outputs (one line of OUTPUT), doStep(t0 + k h, h); after
// the last row the outputs once more. Checks (exit status 1 naming the failed one):
//   - the FMI state machine: doStep and exitInitializationMode before initialization, and
//     doStep after fmi2Terminate, return fmi2Error;
//   - FMU state: the state taken at the middle row, serialized, deserialized into a second
//     instance and set there, replays the second half with bit-identical outputs;
//   - fmi2Reset: the reset instance replays the first rows with bit-identical outputs.
// Warnings and errors the FMU logs are printed to stderr and counted on the last line of stdout.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmi2Functions.h"

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

namespace {

struct Api {
  fmi2InstantiateTYPE* instantiate;
  fmi2FreeInstanceTYPE* freeInstance;
  fmi2SetupExperimentTYPE* setupExperiment;
  fmi2EnterInitializationModeTYPE* enterInit;
  fmi2ExitInitializationModeTYPE* exitInit;
  fmi2TerminateTYPE* terminate;
  fmi2ResetTYPE* reset;
  fmi2GetRealTYPE* getReal;
  fmi2SetRealTYPE* setReal;
  fmi2SetIntegerTYPE* setInteger;
  fmi2GetFMUstateTYPE* getState;
  fmi2SetFMUstateTYPE* setState;
  fmi2FreeFMUstateTYPE* freeState;
  fmi2SerializedFMUstateSizeTYPE* serializedSize;
  fmi2SerializeFMUstateTYPE* serialize;
  fmi2DeSerializeFMUstateTYPE* deserialize;
  fmi2DoStepTYPE* doStep;
};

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

Api load(const std::string& path) {
#ifdef _WIN32
  void* lib = LoadLibraryA(path.c_str());
  if (!lib)
    throw std::runtime_error("LoadLibrary(" + path + ") failed: error " +
                             std::to_string(GetLastError()));
#else
  void* lib = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib) throw std::runtime_error(std::string("dlopen: ") + dlerror());
#endif
  Api a{};
  bind(lib, "fmi2Instantiate", a.instantiate);
  bind(lib, "fmi2FreeInstance", a.freeInstance);
  bind(lib, "fmi2SetupExperiment", a.setupExperiment);
  bind(lib, "fmi2EnterInitializationMode", a.enterInit);
  bind(lib, "fmi2ExitInitializationMode", a.exitInit);
  bind(lib, "fmi2Terminate", a.terminate);
  bind(lib, "fmi2Reset", a.reset);
  bind(lib, "fmi2GetReal", a.getReal);
  bind(lib, "fmi2SetReal", a.setReal);
  bind(lib, "fmi2SetInteger", a.setInteger);
  bind(lib, "fmi2GetFMUstate", a.getState);
  bind(lib, "fmi2SetFMUstate", a.setState);
  bind(lib, "fmi2FreeFMUstate", a.freeState);
  bind(lib, "fmi2SerializedFMUstateSize", a.serializedSize);
  bind(lib, "fmi2SerializeFMUstate", a.serialize);
  bind(lib, "fmi2DeSerializeFMUstate", a.deserialize);
  bind(lib, "fmi2DoStep", a.doStep);
  return a;
}

struct Profile {
  std::string guid;
  std::string resources = "file:///";  ///< fmuResourceLocation (a robot FMU's resources/)
  double step = 1e-3;
  std::vector<std::pair<unsigned, double>> reals;
  std::vector<std::pair<unsigned, int>> integers;
  std::vector<unsigned> inputs, outputs;
  std::vector<std::vector<double>> rows;
};

std::vector<unsigned> readRefs(std::istringstream& line) {
  std::size_t n = 0;
  line >> n;
  std::vector<unsigned> refs(n);
  for (auto& r : refs) line >> r;
  return refs;
}

Profile readProfile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Profile p;
  std::string text;
  for (int lineNo = 1; std::getline(in, text); ++lineNo) {
    std::istringstream line(text);
    std::string key;
    if (!(line >> key)) continue;
    if (key == "guid") {
      line >> p.guid;
    } else if (key == "resources") {
      line >> p.resources;
    } else if (key == "step") {
      line >> p.step;
    } else if (key == "real") {
      std::pair<unsigned, double> v;
      line >> v.first >> v.second;
      p.reals.push_back(v);
    } else if (key == "integer") {
      std::pair<unsigned, int> v;
      line >> v.first >> v.second;
      p.integers.push_back(v);
    } else if (key == "inputs") {
      p.inputs = readRefs(line);
    } else if (key == "outputs") {
      p.outputs = readRefs(line);
    } else if (key == "row") {
      std::vector<double> row(p.inputs.size());
      for (auto& x : row) line >> x;
      p.rows.push_back(row);
    } else {
      throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": unknown '" + key + "'");
    }
    if (line.fail()) throw std::runtime_error(path + ":" + std::to_string(lineNo) + ": bad line");
  }
  return p;
}

int warnings = 0;

void logger(fmi2ComponentEnvironment, fmi2String instance, fmi2Status status, fmi2String category,
            fmi2String message, ...) {
  if (status == fmi2OK) return;
  ++warnings;
  std::fprintf(stderr, "[%s] %s (status %d): %s\n", instance, category, static_cast<int>(status),
               message);
}

const fmi2CallbackFunctions callbacks = {logger, calloc, free, nullptr, nullptr};

void check(fmi2Status s, const char* what) {
  if (s != fmi2OK && s != fmi2Warning)
    throw std::runtime_error(std::string(what) + " returned status " + std::to_string(s));
}

using Lines = std::vector<std::vector<double>>;

class Run {
 public:
  Run(const Api& api, const Profile& p, const char* name) : a_(api), p_(p) {
    c_ = a_.instantiate(name, fmi2CoSimulation, p.guid.c_str(), p.resources.c_str(), &callbacks,
                        fmi2False, fmi2False);
    if (!c_) throw std::runtime_error(std::string("fmi2Instantiate of ") + name + " failed");
  }
  ~Run() { a_.freeInstance(c_); }
  fmi2Component c() const { return c_; }

  void initialize() {
    check(a_.setupExperiment(c_, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    for (const auto& [vr, x] : p_.reals) check(a_.setReal(c_, &vr, 1, &x), "fmi2SetReal");
    for (const auto& [vr, n] : p_.integers) check(a_.setInteger(c_, &vr, 1, &n), "fmi2SetInteger");
    check(a_.enterInit(c_), "fmi2EnterInitializationMode");
    check(a_.exitInit(c_), "fmi2ExitInitializationMode");
  }

  /// Rows [from, to) and, when to is the end, the final outputs.
  Lines play(std::size_t from, std::size_t to) {
    Lines out;
    for (std::size_t k = from; k < to; ++k) {
      const auto& row = p_.rows[k];
      if (!row.empty())
        check(a_.setReal(c_, p_.inputs.data(), row.size(), row.data()), "fmi2SetReal (inputs)");
      out.push_back(outputs());
      check(a_.doStep(c_, static_cast<double>(k) * p_.step, p_.step, fmi2True), "fmi2DoStep");
    }
    if (to == p_.rows.size()) out.push_back(outputs());
    return out;
  }

  std::vector<double> outputs() {
    std::vector<double> y(p_.outputs.size());
    check(a_.getReal(c_, p_.outputs.data(), y.size(), y.data()), "fmi2GetReal (outputs)");
    return y;
  }

 private:
  const Api& a_;
  const Profile& p_;
  fmi2Component c_;
};

void expect(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("check failed: " + what);
}

// The standard's state machine: these calls are errors in these states (FMI 2.0, 4.2.4).
void checkStateMachine(const Api& a, const Profile& p) {
  const int before = warnings;
  {
    Run r(a, p, "order1");
    expect(a.doStep(r.c(), 0.0, p.step, fmi2True) == fmi2Error, "doStep before initialization");
  }
  {
    Run r(a, p, "order2");
    expect(a.exitInit(r.c()) == fmi2Error, "exitInitializationMode before enter");
  }
  {
    Run r(a, p, "order3");
    r.initialize();
    check(a.terminate(r.c()), "fmi2Terminate");
    expect(a.doStep(r.c(), 0.0, p.step, fmi2True) == fmi2Error, "doStep after fmi2Terminate");
  }
  warnings = before;  // the three refusals are logged as errors, as they should be
}

std::vector<fmi2Byte> takeState(const Api& a, fmi2Component c) {
  fmi2FMUstate s = nullptr;
  check(a.getState(c, &s), "fmi2GetFMUstate");
  std::size_t n = 0;
  check(a.serializedSize(c, s, &n), "fmi2SerializedFMUstateSize");
  std::vector<fmi2Byte> bytes(n);
  check(a.serialize(c, s, bytes.data(), n), "fmi2SerializeFMUstate");
  check(a.freeState(c, &s), "fmi2FreeFMUstate");
  return bytes;
}

void restoreState(const Api& a, fmi2Component c, const std::vector<fmi2Byte>& bytes) {
  fmi2FMUstate s = nullptr;
  check(a.deserialize(c, bytes.data(), bytes.size(), &s), "fmi2DeSerializeFMUstate");
  check(a.setState(c, s), "fmi2SetFMUstate");
  check(a.freeState(c, &s), "fmi2FreeFMUstate");
}

bool same(const Lines& x, const Lines& y, std::size_t offset) {
  for (std::size_t k = 0; k < x.size(); ++k)
    if (std::memcmp(x[k].data(), y[offset + k].data(), x[k].size() * sizeof(double)) != 0)
      return false;
  return true;
}

int runAll(const std::string& binary, const std::string& profile, const std::string& output) {
  const Api a = load(binary);
  const Profile p = readProfile(profile);
  checkStateMachine(a, p);

  const std::size_t n = p.rows.size(), mid = n / 2;
  Run main(a, p, "main");
  main.initialize();
  Lines lines = main.play(0, mid);
  const std::vector<fmi2Byte> bytes = takeState(a, main.c());
  const Lines second = main.play(mid, n);
  lines.insert(lines.end(), second.begin(), second.end());

  Run restored(a, p, "restored");
  restored.initialize();
  restoreState(a, restored.c(), bytes);
  expect(same(restored.play(mid, n), lines, mid),
         "outputs after deserializing the state of row " + std::to_string(mid));

  check(a.terminate(main.c()), "fmi2Terminate");
  check(a.reset(main.c()), "fmi2Reset");
  main.initialize();
  expect(same(main.play(0, mid < 20 ? mid : 20), lines, 0), "outputs after fmi2Reset");

  std::FILE* f = std::fopen(output.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + output);
  for (const auto& y : lines) {
    for (std::size_t i = 0; i < y.size(); ++i) std::fprintf(f, i ? " %.17g" : "%.17g", y[i]);
    std::fputc('\n', f);
  }
  std::fclose(f);
  std::printf("rows %zu, state of row %zu: %zu bytes, state machine, serialize, reset: ok\n", n,
              mid, bytes.size());
  std::printf("warnings %d\n", warnings);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s BINARY PROFILE OUTPUT\n", argv[0]);
    return 2;
  }
  try {
    return runAll(argv[1], argv[2], argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fmu_runner: %s: %s\n", argv[1], e.what());
    return 1;
  }
}
