// bench/fmi_step_cost: microseconds per 1 ms step of one FMU in its FMI 2.0 and FMI 3.0 forms
// (DESIGN §19), stepped as a master steps it: every Real input set in one call (its start
// values), doStep, every Real output read in one call; median of several runs. Not a test.
//   fmi_step_cost <unzipped FMI 2.0 FMU> <unzipped FMI 3.0 FMU> [steps] [runs]
// prints "fmi2 <us> fmi3 <us>". The value-reference lists come from each modelDescription.xml
// (the fuzzers' readers); bench/bench_fmi3.py runs it for each FMU of the closed loop.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fmi3FunctionTypes.h"
#include "fmi3_model.hpp"
#include "fmi_api.hpp"
#include "model_description.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kH = 1e-3;

void ignoreLog2(void*, fmi2String, int, fmi2String, fmi2String, ...) {}
void ignoreLog3(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String) {}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double fmi2Cost(const std::string& dir, int steps) {
  const ff::fuzz::ModelDescription md = ff::fuzz::readModelDescription(dir);
  static std::vector<ff::fuzz::FmiApi*> keep;  // never dlclose (as the fuzzer)
  keep.push_back(new ff::fuzz::FmiApi(dir + "/binaries/linux64/" + md.modelIdentifier + ".so"));
  ff::fuzz::FmiApi& api = *keep.back();
  std::vector<fmi2ValueReference> in, out;
  std::vector<double> u, y;
  for (const auto& v : md.variables) {
    if (v.type != ff::fuzz::VarType::Real) continue;
    if (v.causality == "input") in.push_back(v.vr), u.push_back(v.start);
    if (v.causality == "output") out.push_back(v.vr), y.push_back(0.0);
  }
  ff::fuzz::CallbackFunctions cb{&ignoreLog2, std::calloc, std::free, nullptr, nullptr};
  const std::string uri = "file://" + dir + "/resources";
  fmi2Component c = api.instantiate("bench", 1, md.guid.c_str(), uri.c_str(), &cb, 0, 0);
  if (!c) throw std::runtime_error(dir + ": fmi2Instantiate failed");
  api.setupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
  api.enterInitializationMode(c);
  api.exitInitializationMode(c);
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) {
    int s = api.setReal(c, in.data(), in.size(), u.data());
    s |= api.doStep(c, k * kH, kH, 1);
    s |= api.getReal(c, out.data(), out.size(), y.data());
    if (s > 1) throw std::runtime_error(dir + ": step " + std::to_string(k) + " failed");
  }
  const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / steps;
  api.freeInstance(c);
  return us;
}

double fmi3Cost(const std::string& dir, int steps) {
  const ff::fuzz3::Model md = ff::fuzz3::readModel(dir);
  const std::string lib = dir + "/binaries/x86_64-linux/" + md.identifier + ".so";
  void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) throw std::runtime_error("dlopen " + lib);
  auto sym = [h](const char* name) {
    void* p = dlsym(h, name);
    if (!p) throw std::runtime_error(std::string("no ") + name);
    return p;
  };
  auto inst =
      reinterpret_cast<fmi3InstantiateCoSimulationTYPE*>(sym("fmi3InstantiateCoSimulation"));
  auto enter =
      reinterpret_cast<fmi3EnterInitializationModeTYPE*>(sym("fmi3EnterInitializationMode"));
  auto exit = reinterpret_cast<fmi3ExitInitializationModeTYPE*>(sym("fmi3ExitInitializationMode"));
  auto set = reinterpret_cast<fmi3SetFloat64TYPE*>(sym("fmi3SetFloat64"));
  auto get = reinterpret_cast<fmi3GetFloat64TYPE*>(sym("fmi3GetFloat64"));
  auto step = reinterpret_cast<fmi3DoStepTYPE*>(sym("fmi3DoStep"));
  auto freeInstance = reinterpret_cast<fmi3FreeInstanceTYPE*>(sym("fmi3FreeInstance"));
  std::vector<fmi3ValueReference> in, out;
  std::vector<double> u, y;
  for (const auto& v : md.variables) {
    if (v.type != "Float64") continue;
    if (v.causality == "input") {
      in.push_back(v.vr);
      for (unsigned k = 0; k < v.size; ++k) u.push_back(k < v.start.size() ? v.start[k] : 0.0);
    }
    if (v.causality == "output") out.push_back(v.vr), y.resize(y.size() + v.size);
  }
  const std::string resources = dir + "/resources/";
  fmi3Instance c = inst("bench", md.token.c_str(), resources.c_str(), false, false, false, false,
                        nullptr, 0, nullptr, &ignoreLog3, nullptr);
  if (!c) throw std::runtime_error(dir + ": fmi3InstantiateCoSimulation failed");
  enter(c, false, 0.0, 0.0, false, 0.0);
  exit(c);
  bool event = false, terminate = false, early = false;
  double last = 0.0;
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) {
    int s = set(c, in.data(), in.size(), u.data(), u.size());
    s |= step(c, k * kH, kH, true, &event, &terminate, &early, &last);
    s |= get(c, out.data(), out.size(), y.data(), y.size());
    if (s > 1) throw std::runtime_error(dir + ": step " + std::to_string(k) + " failed");
  }
  const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / steps;
  freeInstance(c);
  return us;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fmi_step_cost FMI2_DIR FMI3_DIR [steps] [runs]\n");
    return 2;
  }
  const int steps = argc > 3 ? std::atoi(argv[3]) : 5000;
  const int runs = argc > 4 ? std::atoi(argv[4]) : 7;
  try {
    std::vector<double> a, b;
    for (int r = 0; r < runs; ++r) {  // interleaved, so that a load change hits both alike
      a.push_back(fmi2Cost(argv[1], steps));
      b.push_back(fmi3Cost(argv[2], steps));
    }
    std::printf("fmi2 %.3f fmi3 %.3f\n", median(a), median(b));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fmi_step_cost: %s\n", e.what());
    return 1;
  }
  return 0;
}
