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
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmi2Functions.h"
#include "runner_common.hpp"

namespace {

using runner::bind;
using runner::Lines;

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

Api load(const std::string& path) {
  void* lib = runner::openLibrary(path);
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
  Profile p;
  runner::readDirectives(path, [&p](const std::string& key, std::istringstream& line) {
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
      p.rows.push_back(runner::readRow(line, p.inputs.size()));
    } else {
      return false;
    }
    return true;
  });
  return p;
}

void logger(fmi2ComponentEnvironment, fmi2String instance, fmi2Status status, fmi2String category,
            fmi2String message, ...) {
  if (status == fmi2OK) return;
  ++runner::warnings;
  std::fprintf(stderr, "[%s] %s (status %d): %s\n", instance, category, static_cast<int>(status),
               message);
}

const fmi2CallbackFunctions callbacks = {logger, calloc, free, nullptr, nullptr};

void check(fmi2Status s, const char* what) {
  if (s != fmi2OK && s != fmi2Warning)
    throw std::runtime_error(std::string(what) + " returned status " + std::to_string(s));
}

class Run {
 public:
  Run(const Api& api, const Profile& p, const char* name) : a_(api), p_(p) {
    c_ = a_.instantiate(name, fmi2CoSimulation, p.guid.c_str(), p.resources.c_str(), &callbacks,
                        fmi2False, fmi2False);
    if (!c_) throw std::runtime_error(std::string("fmi2Instantiate of ") + name + " failed");
  }
  ~Run() { a_.freeInstance(c_); }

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

  std::vector<fmi2Byte> takeState() {
    fmi2FMUstate s = nullptr;
    check(a_.getState(c_, &s), "fmi2GetFMUstate");
    std::size_t n = 0;
    check(a_.serializedSize(c_, s, &n), "fmi2SerializedFMUstateSize");
    std::vector<fmi2Byte> bytes(n);
    check(a_.serialize(c_, s, bytes.data(), n), "fmi2SerializeFMUstate");
    check(a_.freeState(c_, &s), "fmi2FreeFMUstate");
    return bytes;
  }

  void restoreState(const std::vector<fmi2Byte>& bytes) {
    fmi2FMUstate s = nullptr;
    check(a_.deserialize(c_, bytes.data(), bytes.size(), &s), "fmi2DeSerializeFMUstate");
    check(a_.setState(c_, s), "fmi2SetFMUstate");
    check(a_.freeState(c_, &s), "fmi2FreeFMUstate");
  }

  void terminate() { check(a_.terminate(c_), "fmi2Terminate"); }
  void reset() { check(a_.reset(c_), "fmi2Reset"); }

  // The standard's state machine (FMI 2.0, 4.2.4): these calls are errors where
  // runner::checkStateMachine makes them.
  bool stepRefused() { return a_.doStep(c_, 0.0, p_.step, fmi2True) == fmi2Error; }
  bool exitInitRefused() { return a_.exitInit(c_) == fmi2Error; }

 private:
  const Api& a_;
  const Profile& p_;
  fmi2Component c_;
};

}  // namespace

int main(int argc, char** argv) {
  return runner::runMain(
      argc, argv, "fmu_runner",
      [](const std::string& binary, const std::string& profile, const std::string& output) {
        const Api a = load(binary);
        const Profile p = readProfile(profile);
        return runner::runAll<Run>(a, p, output, "fmi2");
      });
}
