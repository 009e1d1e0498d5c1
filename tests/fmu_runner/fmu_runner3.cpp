// fmu_runner3: fmu_runner (fmu_runner.cpp) for an FMI 3.0 co-simulation binary. It runs one
// binary alone through a fixed input profile and checks what an importer relies on. Built for
// the host (dlopen) and with MinGW-w64 (LoadLibrary), so that the x86_64-linux and the
// x86_64-windows binary of an FMU run under the same driver, the latter under Wine.
//
//   fmu_runner3 BINARY PROFILE OUTPUT
//
// PROFILE (written by tests/py/fmurun3.py), one directive a line:
//   token T                 the FMU's instantiationToken
//   resources PATH          the resourcePath (absent: none)
//   step H                  communication step size (s)
//   float64 VR X / int64 VR N / int32 VR N   start values set before initialization
//                           (int64 for an Enumeration)
//   inputs N VR C...        the N Float64 input value references with their element counts
//   outputs M VR C...       the Float64 output value references written to OUTPUT, as inputs
//   row X...                one communication point: the inputs' elements, in order
// Per row k: set the inputs, get the outputs (one line of OUTPUT), doStep(t0 + k h, h); after
// the last row the outputs once more. Checks (exit status 1 naming the failed one):
//   - the FMI 3.0 state machine: doStep and exitInitializationMode before initialization, and
//     doStep after fmi3Terminate, return fmi3Error;
//   - FMU state: the state taken at the middle row, serialized, deserialized into a second
//     instance and set there, replays the second half with bit-identical outputs;
//   - fmi3Reset: the reset instance replays the first rows with bit-identical outputs.
// Warnings and errors the FMU logs are printed to stderr and counted on the last line of stdout.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmi3FunctionTypes.h"

#ifdef _WIN32
#include <windows.h>
#else
#include <dlfcn.h>
#endif

namespace {

struct Api {
  fmi3InstantiateCoSimulationTYPE* instantiate;
  fmi3FreeInstanceTYPE* freeInstance;
  fmi3EnterInitializationModeTYPE* enterInit;
  fmi3ExitInitializationModeTYPE* exitInit;
  fmi3TerminateTYPE* terminate;
  fmi3ResetTYPE* reset;
  fmi3GetFloat64TYPE* getFloat64;
  fmi3SetFloat64TYPE* setFloat64;
  fmi3SetInt64TYPE* setInt64;
  fmi3SetInt32TYPE* setInt32;
  fmi3GetFMUStateTYPE* getState;
  fmi3SetFMUStateTYPE* setState;
  fmi3FreeFMUStateTYPE* freeState;
  fmi3SerializedFMUStateSizeTYPE* serializedSize;
  fmi3SerializeFMUStateTYPE* serialize;
  fmi3DeserializeFMUStateTYPE* deserialize;
  fmi3DoStepTYPE* doStep;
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
  bind(lib, "fmi3InstantiateCoSimulation", a.instantiate);
  bind(lib, "fmi3FreeInstance", a.freeInstance);
  bind(lib, "fmi3EnterInitializationMode", a.enterInit);
  bind(lib, "fmi3ExitInitializationMode", a.exitInit);
  bind(lib, "fmi3Terminate", a.terminate);
  bind(lib, "fmi3Reset", a.reset);
  bind(lib, "fmi3GetFloat64", a.getFloat64);
  bind(lib, "fmi3SetFloat64", a.setFloat64);
  bind(lib, "fmi3SetInt64", a.setInt64);
  bind(lib, "fmi3SetInt32", a.setInt32);
  bind(lib, "fmi3GetFMUState", a.getState);
  bind(lib, "fmi3SetFMUState", a.setState);
  bind(lib, "fmi3FreeFMUState", a.freeState);
  bind(lib, "fmi3SerializedFMUStateSize", a.serializedSize);
  bind(lib, "fmi3SerializeFMUState", a.serialize);
  bind(lib, "fmi3DeserializeFMUState", a.deserialize);
  bind(lib, "fmi3DoStep", a.doStep);
  return a;
}

/// Value references with the element count of each (1 for a scalar).
struct Refs {
  std::vector<fmi3ValueReference> vrs;
  std::size_t values = 0;  ///< the sum of the counts
};

struct Profile {
  std::string token;
  std::string resources;  ///< empty: resourcePath NULL
  double step = 1e-3;
  std::vector<std::pair<fmi3ValueReference, double>> float64s;
  std::vector<std::pair<fmi3ValueReference, long long>> int64s, int32s;
  Refs inputs, outputs;
  std::vector<std::vector<double>> rows;
};

Refs readRefs(std::istringstream& line) {
  std::size_t n = 0;
  line >> n;
  Refs refs;
  refs.vrs.resize(n);
  for (auto& r : refs.vrs) {
    std::size_t count = 0;
    line >> r >> count;
    refs.values += count;
  }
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
    if (key == "token") {
      line >> p.token;
    } else if (key == "resources") {
      line >> p.resources;
    } else if (key == "step") {
      line >> p.step;
    } else if (key == "float64") {
      std::pair<fmi3ValueReference, double> v;
      line >> v.first >> v.second;
      p.float64s.push_back(v);
    } else if (key == "int64" || key == "int32") {
      std::pair<fmi3ValueReference, long long> v;
      line >> v.first >> v.second;
      (key == "int64" ? p.int64s : p.int32s).push_back(v);
    } else if (key == "inputs") {
      p.inputs = readRefs(line);
    } else if (key == "outputs") {
      p.outputs = readRefs(line);
    } else if (key == "row") {
      std::vector<double> row(p.inputs.values);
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

// FMI 3.0 passes no instance name to the logger: the instance environment is the name.
void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
            fmi3String message) {
  if (status == fmi3OK) return;
  ++warnings;
  std::fprintf(stderr, "[%s] %s (status %d): %s\n", static_cast<const char*>(env), category,
               static_cast<int>(status), message);
}

void check(fmi3Status s, const char* what) {
  if (s != fmi3OK && s != fmi3Warning)
    throw std::runtime_error(std::string(what) + " returned status " + std::to_string(s));
}

using Lines = std::vector<std::vector<double>>;

class Run {
 public:
  Run(const Api& api, const Profile& p, const char* name) : a_(api), p_(p) {
    inst_ = a_.instantiate(
        name, p.token.c_str(), p.resources.empty() ? nullptr : p.resources.c_str(), fmi3False,
        fmi3False, fmi3False, fmi3False, nullptr, 0, const_cast<char*>(name), logger, nullptr);
    if (!inst_)
      throw std::runtime_error(std::string("fmi3InstantiateCoSimulation of ") + name + " failed");
  }
  ~Run() { a_.freeInstance(inst_); }
  fmi3Instance inst() const { return inst_; }

  void initialize() {
    for (const auto& [vr, x] : p_.float64s)
      check(a_.setFloat64(inst_, &vr, 1, &x, 1), "fmi3SetFloat64");
    for (const auto& [vr, n] : p_.int64s) {
      const fmi3Int64 v = n;
      check(a_.setInt64(inst_, &vr, 1, &v, 1), "fmi3SetInt64");
    }
    for (const auto& [vr, n] : p_.int32s) {
      const fmi3Int32 v = static_cast<fmi3Int32>(n);
      check(a_.setInt32(inst_, &vr, 1, &v, 1), "fmi3SetInt32");
    }
    check(a_.enterInit(inst_, fmi3False, 0.0, 0.0, fmi3False, 0.0), "fmi3EnterInitializationMode");
    check(a_.exitInit(inst_), "fmi3ExitInitializationMode");
  }

  /// Rows [from, to) and, when to is the end, the final outputs.
  Lines play(std::size_t from, std::size_t to) {
    Lines out;
    for (std::size_t k = from; k < to; ++k) {
      const auto& row = p_.rows[k];
      if (!row.empty())
        check(a_.setFloat64(inst_, p_.inputs.vrs.data(), p_.inputs.vrs.size(), row.data(),
                            row.size()),
              "fmi3SetFloat64 (inputs)");
      out.push_back(outputs());
      fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
      fmi3Float64 last = 0.0;
      check(a_.doStep(inst_, static_cast<double>(k) * p_.step, p_.step, fmi3True, &event,
                      &terminate, &early, &last),
            "fmi3DoStep");
      if (terminate || early) throw std::runtime_error("fmi3DoStep ended early");
    }
    if (to == p_.rows.size()) out.push_back(outputs());
    return out;
  }

  std::vector<double> outputs() {
    std::vector<double> y(p_.outputs.values);
    check(a_.getFloat64(inst_, p_.outputs.vrs.data(), p_.outputs.vrs.size(), y.data(), y.size()),
          "fmi3GetFloat64 (outputs)");
    return y;
  }

 private:
  const Api& a_;
  const Profile& p_;
  fmi3Instance inst_;
};

void expect(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("check failed: " + what);
}

fmi3Status stepOnce(const Api& a, fmi3Instance inst, double h) {
  fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
  fmi3Float64 last = 0.0;
  return a.doStep(inst, 0.0, h, fmi3True, &event, &terminate, &early, &last);
}

// The standard's state machine: these calls are errors in these states (FMI 3.0, 4.3).
void checkStateMachine(const Api& a, const Profile& p) {
  const int before = warnings;
  {
    Run r(a, p, "order1");
    expect(stepOnce(a, r.inst(), p.step) == fmi3Error, "doStep before initialization");
  }
  {
    Run r(a, p, "order2");
    expect(a.exitInit(r.inst()) == fmi3Error, "exitInitializationMode before enter");
  }
  {
    Run r(a, p, "order3");
    r.initialize();
    check(a.terminate(r.inst()), "fmi3Terminate");
    expect(stepOnce(a, r.inst(), p.step) == fmi3Error, "doStep after fmi3Terminate");
  }
  warnings = before;  // the three refusals are logged as errors, as they should be
}

std::vector<fmi3Byte> takeState(const Api& a, fmi3Instance inst) {
  fmi3FMUState s = nullptr;
  check(a.getState(inst, &s), "fmi3GetFMUState");
  std::size_t n = 0;
  check(a.serializedSize(inst, s, &n), "fmi3SerializedFMUStateSize");
  std::vector<fmi3Byte> bytes(n);
  check(a.serialize(inst, s, bytes.data(), n), "fmi3SerializeFMUState");
  check(a.freeState(inst, &s), "fmi3FreeFMUState");
  return bytes;
}

void restoreState(const Api& a, fmi3Instance inst, const std::vector<fmi3Byte>& bytes) {
  fmi3FMUState s = nullptr;
  check(a.deserialize(inst, bytes.data(), bytes.size(), &s), "fmi3DeserializeFMUState");
  check(a.setState(inst, s), "fmi3SetFMUState");
  check(a.freeState(inst, &s), "fmi3FreeFMUState");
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
  const std::vector<fmi3Byte> bytes = takeState(a, main.inst());
  const Lines second = main.play(mid, n);
  lines.insert(lines.end(), second.begin(), second.end());

  Run restored(a, p, "restored");
  restored.initialize();
  restoreState(a, restored.inst(), bytes);
  expect(same(restored.play(mid, n), lines, mid),
         "outputs after deserializing the state of row " + std::to_string(mid));

  check(a.terminate(main.inst()), "fmi3Terminate");
  check(a.reset(main.inst()), "fmi3Reset");
  main.initialize();
  expect(same(main.play(0, mid < 20 ? mid : 20), lines, 0), "outputs after fmi3Reset");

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
    std::fprintf(stderr, "fmu_runner3: %s: %s\n", argv[1], e.what());
    return 1;
  }
}
