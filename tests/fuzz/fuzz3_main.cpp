// fmi3_fuzz: random FMI 3.0 call sequences against one FMU binary (dlopen), co-simulation and,
// where the FMU has it, Model Exchange (DESIGN §19), checked against the model of
// fmi3_model.hpp. Usage:
//   fmi3_fuzz <unzipped FMU dir> [--sequences N] [--seed S] [--calls L] [--trace]
// Sequence k runs from seed S + k (S = 1; N = $FREEFLOAT_FUZZ_SEQUENCES, else 200). A sequence
// fails when
//   - a call the standard forbids in the current state, or with arguments it must refuse
//     (non-finite values, unknown or wrong-typed value references, an nValues that is not the
//     variables' element count, variables not settable there, h <= 0, a step not from the
//     instance time, a wrong number of states, a corrupted serialized state), returns anything
//     but fmi3Error;
//   - any call returns fmi3Fatal or a value that is no fmi3Status;
//   - a Float64 read with fmi3OK/fmi3Warning is not finite, or fmi3Error comes without a message;
//   - in a sequence of legal calls only (a third of them), any call returns fmi3Error.
// Built with the sanitizers (FREEFLOAT_SANITIZE), a sanitizer report aborts it.
#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmi3FunctionTypes.h"
#include "fmi3_model.hpp"

namespace ff::fuzz3 {
namespace {

struct Api {
  void* handle = nullptr;
  fmi3InstantiateCoSimulationTYPE* fmi3InstantiateCoSimulation = nullptr;
  fmi3InstantiateModelExchangeTYPE* fmi3InstantiateModelExchange = nullptr;
  fmi3FreeInstanceTYPE* fmi3FreeInstance = nullptr;
  fmi3EnterInitializationModeTYPE* fmi3EnterInitializationMode = nullptr;
  fmi3ExitInitializationModeTYPE* fmi3ExitInitializationMode = nullptr;
  fmi3TerminateTYPE* fmi3Terminate = nullptr;
  fmi3ResetTYPE* fmi3Reset = nullptr;
  fmi3GetFloat64TYPE* fmi3GetFloat64 = nullptr;
  fmi3SetFloat64TYPE* fmi3SetFloat64 = nullptr;
  fmi3GetInt32TYPE* fmi3GetInt32 = nullptr;
  fmi3SetInt32TYPE* fmi3SetInt32 = nullptr;
  fmi3GetBooleanTYPE* fmi3GetBoolean = nullptr;
  fmi3SetBooleanTYPE* fmi3SetBoolean = nullptr;
  fmi3DoStepTYPE* fmi3DoStep = nullptr;
  fmi3GetFMUStateTYPE* fmi3GetFMUState = nullptr;
  fmi3SetFMUStateTYPE* fmi3SetFMUState = nullptr;
  fmi3FreeFMUStateTYPE* fmi3FreeFMUState = nullptr;
  fmi3SerializedFMUStateSizeTYPE* fmi3SerializedFMUStateSize = nullptr;
  fmi3SerializeFMUStateTYPE* fmi3SerializeFMUState = nullptr;
  fmi3DeserializeFMUStateTYPE* fmi3DeserializeFMUState = nullptr;
  fmi3EnterEventModeTYPE* fmi3EnterEventMode = nullptr;
  fmi3EnterContinuousTimeModeTYPE* fmi3EnterContinuousTimeMode = nullptr;
  fmi3UpdateDiscreteStatesTYPE* fmi3UpdateDiscreteStates = nullptr;
  fmi3CompletedIntegratorStepTYPE* fmi3CompletedIntegratorStep = nullptr;
  fmi3SetTimeTYPE* fmi3SetTime = nullptr;
  fmi3SetContinuousStatesTYPE* fmi3SetContinuousStates = nullptr;
  fmi3GetContinuousStateDerivativesTYPE* fmi3GetContinuousStateDerivatives = nullptr;
  fmi3GetContinuousStatesTYPE* fmi3GetContinuousStates = nullptr;
  fmi3EnterConfigurationModeTYPE* fmi3EnterConfigurationMode = nullptr;
  explicit Api(const std::string& library) {
    handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw std::runtime_error("dlopen " + library + ": " + dlerror());
    bind(fmi3InstantiateCoSimulation, "fmi3InstantiateCoSimulation");
    bind(fmi3InstantiateModelExchange, "fmi3InstantiateModelExchange");
    bind(fmi3FreeInstance, "fmi3FreeInstance");
    bind(fmi3EnterInitializationMode, "fmi3EnterInitializationMode");
    bind(fmi3ExitInitializationMode, "fmi3ExitInitializationMode");
    bind(fmi3Terminate, "fmi3Terminate");
    bind(fmi3Reset, "fmi3Reset");
    bind(fmi3GetFloat64, "fmi3GetFloat64");
    bind(fmi3SetFloat64, "fmi3SetFloat64");
    bind(fmi3GetInt32, "fmi3GetInt32");
    bind(fmi3SetInt32, "fmi3SetInt32");
    bind(fmi3GetBoolean, "fmi3GetBoolean");
    bind(fmi3SetBoolean, "fmi3SetBoolean");
    bind(fmi3DoStep, "fmi3DoStep");
    bind(fmi3GetFMUState, "fmi3GetFMUState");
    bind(fmi3SetFMUState, "fmi3SetFMUState");
    bind(fmi3FreeFMUState, "fmi3FreeFMUState");
    bind(fmi3SerializedFMUStateSize, "fmi3SerializedFMUStateSize");
    bind(fmi3SerializeFMUState, "fmi3SerializeFMUState");
    bind(fmi3DeserializeFMUState, "fmi3DeserializeFMUState");
    bind(fmi3EnterEventMode, "fmi3EnterEventMode");
    bind(fmi3EnterContinuousTimeMode, "fmi3EnterContinuousTimeMode");
    bind(fmi3UpdateDiscreteStates, "fmi3UpdateDiscreteStates");
    bind(fmi3CompletedIntegratorStep, "fmi3CompletedIntegratorStep");
    bind(fmi3SetTime, "fmi3SetTime");
    bind(fmi3SetContinuousStates, "fmi3SetContinuousStates");
    bind(fmi3GetContinuousStateDerivatives, "fmi3GetContinuousStateDerivatives");
    bind(fmi3GetContinuousStates, "fmi3GetContinuousStates");
    bind(fmi3EnterConfigurationMode, "fmi3EnterConfigurationMode");
  }

 private:
  template <class F>
  void bind(F*& f, const char* name) {
    f = reinterpret_cast<F*>(dlsym(handle, name));
    if (!f) throw std::runtime_error(std::string("the FMU binary does not export ") + name);
  }
};

const char* statusName(int s) {
  static const char* names[] = {"OK", "Warning", "Discard", "Error", "Fatal"};
  return s >= 0 && s <= 4 ? names[s] : "not-a-status";
}

class Sequence {
 public:
  Sequence(Api& api, const Model& md, const std::string& dir, std::uint64_t seed, int calls)
      : api_(api), md_(md), resources_(dir + "/resources/"), rng_(seed), calls_(calls) {
    strict_ = seed % 3 == 0;  // a third of the sequences make legal calls only
    chaos_ = strict_ ? 0.0 : uniform() < 0.5 ? 0.05 : 0.3;
    for (const auto& v : md_.variables) {
      if (v.type == "Float64" && v.causality != "independent") reals_.push_back(&v);
      if (v.type == "Int32" || v.type == "Boolean") others_.push_back(&v);
    }
  }
  ~Sequence() {
    for (auto& s : saved_)
      if (!insts_.empty()) api_.fmi3FreeFMUState(insts_[0].c, &s.s);
    for (auto& i : insts_) api_.fmi3FreeInstance(i.c);
  }
  bool run(bool trace) {
    trace_ = trace;
    for (int k = 0; k < calls_ && failure_.empty(); ++k) step();
    return failure_.empty();
  }
  const std::string& failure() const { return failure_; }
  const std::vector<std::string>& log() const { return lines_; }

 private:
  struct Inst {
    fmi3Instance c = nullptr;
    bool me = false;
    unsigned state = kInstantiated;
    double time = 0.0;
  };
  struct Saved {
    fmi3FMUState s = nullptr;
    unsigned state = 0;
    double time = 0.0;
    bool me = false;  ///< made by a Model Exchange instance
  };

  double uniform() { return std::uniform_real_distribution<double>(0, 1)(rng_); }
  bool chance(double p) { return uniform() < p; }
  std::size_t pick(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }
  double bad() {
    const double v[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(), -1e308, 1e20};
    return v[pick(4)];
  }

  static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String,
                     fmi3String message) {
    auto* self = static_cast<Sequence*>(env);
    if (status == fmi3Error) ++self->errors_;
    if (!message || !*message) self->badLog_ = "an empty message";
    if (message && std::strchr(message, '\n')) self->badLog_ = "a message of several lines";
    if (message) self->last_ = message;
  }

  /// Checks status s of `what` on instance i: mustError -> fmi3Error required; legal calls of a
  /// strict sequence must not fail. Error moves the oracle to Error.
  int check(Inst* i, const std::string& what, fmi3Status status, bool mustError) {
    const int s = static_cast<int>(status);
    std::string line = what + " -> " + statusName(s);
    if (s == fmi3Error) line += "  [" + last_ + "]";
    lines_.push_back(line);
    if (trace_) std::fprintf(stderr, "  %s\n", line.c_str());
    if (s < 0 || s > 3) fail(what + " returned " + statusName(s));
    if (mustError && s != fmi3Error) fail(what + " must be refused with fmi3Error");
    if (!mustError && strict_ && s == fmi3Error) fail(what + " is legal but failed: " + last_);
    if (s == fmi3Error && errors_ == 0) fail(what + " returned fmi3Error without a message");
    if (!badLog_.empty()) fail(what + " logged " + badLog_);
    if (i && (s == fmi3Error || mustError)) i->state = kErrorState;
    errors_ = 0;
    badLog_.clear();
    last_.clear();
    return s;
  }
  void fail(const std::string& why) {
    if (failure_.empty()) failure_ = why;
  }
  /// Whether a call allowed in `mask` is made: always when legal, else with probability chaos.
  bool attempt(const Inst& i, unsigned mask) { return (i.state & mask) || chance(chaos_); }

  void step();
  void instantiate();
  void lifecycle(Inst& i);
  void values(Inst& i);
  void doStep(Inst& i);
  void modelExchange(Inst& i);
  void fmuState(Inst& i);

  Api& api_;
  const Model& md_;
  std::string resources_;
  std::mt19937_64 rng_;
  int calls_;
  bool strict_ = false, trace_ = false;
  double chaos_ = 0;
  std::vector<const Variable*> reals_, others_;
  std::vector<Inst> insts_;
  std::vector<Saved> saved_;
  std::vector<std::vector<fmi3Byte>> blobs_;
  std::vector<std::string> lines_;
  std::string failure_, badLog_, last_;
  int errors_ = 0, serial_ = 0;
};

void Sequence::step() {
  if (insts_.empty() || chance(0.02)) return instantiate();
  Inst& i = insts_[pick(insts_.size())];
  const double r = uniform();
  if (r < 0.15) return lifecycle(i);
  if (r < 0.45) return values(i);
  if (r < 0.75) return i.me ? modelExchange(i) : doStep(i);
  if (r < 0.9) return fmuState(i);
  if (!strict_ && chance(0.2)) {  // configuration mode: no structural parameter to configure
    check(&i, "fmi3EnterConfigurationMode", api_.fmi3EnterConfigurationMode(i.c), true);
    return;
  }
  if (insts_.size() > 1 || chance(0.1)) {
    const std::size_t k = static_cast<std::size_t>(&i - insts_.data());
    if (insts_.size() == 1) {  // the FMU states go with the last instance that can free them
      for (auto& saved : saved_) api_.fmi3FreeFMUState(i.c, &saved.s);
      saved_.clear();
    }
    api_.fmi3FreeInstance(i.c);
    lines_.push_back("fmi3FreeInstance");
    insts_.erase(insts_.begin() + static_cast<long>(k));
  }
}

void Sequence::instantiate() {
  if (insts_.size() >= 3) return;
  const bool me = md_.modelExchange && (!md_.coSimulation || chance(0.5));
  const bool badToken = !strict_ && chance(0.1);
  const std::string token = badToken ? "{00000000-0000-0000-0000-000000000000}" : md_.token;
  const std::string name = "i" + std::to_string(++serial_);
  fmi3Instance c =
      me ? api_.fmi3InstantiateModelExchange(name.c_str(), token.c_str(), resources_.c_str(), false,
                                             true, this, &Sequence::logger)
         : api_.fmi3InstantiateCoSimulation(name.c_str(), token.c_str(), resources_.c_str(), false,
                                            true, false, false, nullptr, 0, this, &Sequence::logger,
                                            nullptr);
  lines_.push_back(
      std::string(me ? "fmi3InstantiateModelExchange" : "fmi3InstantiateCoSimulation") +
      (badToken ? " (wrong token)" : "") + (c ? " -> instance" : " -> NULL"));
  if (badToken && c) fail("an instance for a wrong instantiation token");
  if (!badToken && !c) fail("a valid instantiation was refused: " + last_);
  errors_ = 0;
  last_.clear();
  if (c) insts_.push_back({c, me, kInstantiated, 0.0});
}

void Sequence::lifecycle(Inst& i) {
  const double r = uniform();
  if (r < 0.35 && attempt(i, kInstantiated)) {
    const bool badArgs = !strict_ && chance(0.15);
    const double start = badArgs ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    const fmi3Status s = api_.fmi3EnterInitializationMode(i.c, false, 0.0, start, false, 0.0);
    if (check(&i, "fmi3EnterInitializationMode", s, !(i.state & kInstantiated) || badArgs) <= 1)
      i.state = kInitializationMode, i.time = 0.0;
  } else if (r < 0.7 && attempt(i, kInitializationMode)) {
    const fmi3Status s = api_.fmi3ExitInitializationMode(i.c);
    if (check(&i, "fmi3ExitInitializationMode", s, !(i.state & kInitializationMode)) <= 1)
      i.state = i.me ? kEventMode : kStepMode;
  } else if (r < 0.85 && attempt(i, allowed::kTerminate)) {
    if (check(&i, "fmi3Terminate", api_.fmi3Terminate(i.c), !(i.state & allowed::kTerminate)) <= 1)
      i.state = kTerminated;
  } else if (chance(0.5)) {
    if (check(&i, "fmi3Reset", api_.fmi3Reset(i.c), false) <= 1) i.state = kInstantiated;
  }
}

void Sequence::values(Inst& i) {
  if (!attempt(i, allowed::kGet | allowed::kSet)) return;
  const bool get = chance(0.5);
  const unsigned mask = get ? allowed::kGet : allowed::kSet;
  const bool typed = others_.empty() || chance(0.8);
  std::vector<const Variable*> vars;
  for (int k = 0, n = 1 + static_cast<int>(pick(3)); k < n; ++k)
    vars.push_back(typed ? reals_[pick(reals_.size())] : others_[pick(others_.size())]);
  std::vector<fmi3ValueReference> vrs;
  std::size_t n = 0;
  bool mustError = !(i.state & mask);
  for (const Variable* v : vars) {
    vrs.push_back(v->vr);
    n += v->size;
    if (!get && !settable(*v, i.state)) mustError = true;
  }
  if (!strict_ && chance(0.1)) {  // the wrong count or an unknown reference
    mustError = true;
    if (chance(0.5))
      n += 1;
    else
      vrs[0] = 4000000000u;
  }
  if (strict_ && mustError) return;
  std::string what =
      std::string(get ? "fmi3Get" : "fmi3Set") + (typed ? "Float64" : "Int32/Boolean");
  for (const Variable* v : vars) what += " " + v->name;
  if (typed) {
    std::vector<fmi3Float64> x(n + 1);
    for (std::size_t k = 0, e = 0; k < vars.size() && e < n; ++k)
      for (unsigned j = 0; j < vars[k]->size && e < n; ++j, ++e)
        x[e] = j < vars[k]->start.size() ? vars[k]->start[j] : 0.0;
    if (!get && !strict_ && chance(0.1))
      x[0] = bad(), mustError = mustError || !std::isfinite(x[0]);
    const fmi3Status s = get ? api_.fmi3GetFloat64(i.c, vrs.data(), vrs.size(), x.data(), n)
                             : api_.fmi3SetFloat64(i.c, vrs.data(), vrs.size(), x.data(), n);
    if (check(&i, what, s, mustError) <= 1 && get)
      for (std::size_t k = 0; k < n; ++k)
        if (!std::isfinite(x[k])) fail(what + " gave a value that is not finite");
    return;
  }
  // Int32 and Boolean variables of one kind per call: read with their type, set to their start
  const bool boolean = vars[0]->type == "Boolean";
  for (const Variable* v : vars) mustError = mustError || (v->type == "Boolean") != boolean;
  if (strict_ && mustError) return;
  std::vector<fmi3Int32> ints(n + 1, 0);
  std::unique_ptr<fmi3Boolean[]> bools(new fmi3Boolean[n + 1]());
  for (std::size_t k = 0; k < vars.size() && k < n; ++k)
    if (!vars[k]->start.empty())
      ints[k] = static_cast<fmi3Int32>(vars[k]->start[0]), bools[k] = vars[k]->start[0] != 0;
  const fmi3Status s =
      boolean ? (get ? api_.fmi3GetBoolean(i.c, vrs.data(), vrs.size(), bools.get(), n)
                     : api_.fmi3SetBoolean(i.c, vrs.data(), vrs.size(), bools.get(), n))
              : (get ? api_.fmi3GetInt32(i.c, vrs.data(), vrs.size(), ints.data(), n)
                     : api_.fmi3SetInt32(i.c, vrs.data(), vrs.size(), ints.data(), n));
  check(&i, what, s, mustError);
}

void Sequence::doStep(Inst& i) {
  if (!attempt(i, kStepMode)) return;
  double t = i.time, h = 1e-3;
  bool badArgs = false;
  if (!strict_ && chance(0.1)) {
    badArgs = true;
    if (chance(0.5))
      h = chance(0.5) ? -1e-3 : std::numeric_limits<double>::quiet_NaN();
    else
      t = i.time + 1.0;
  }
  fmi3Boolean event = false, terminate = false, early = false;
  fmi3Float64 last = 0.0;
  const fmi3Status s = api_.fmi3DoStep(i.c, t, h, true, &event, &terminate, &early, &last);
  const int r = check(&i, "fmi3DoStep t=" + std::to_string(t) + " h=" + std::to_string(h), s,
                      !(i.state & kStepMode) || badArgs || (h != h));
  if (r <= 1) i.time = t + h;
  if (r <= 2 && (event || terminate || early))
    fail("fmi3DoStep asked for an event, end or early return");
}

void Sequence::modelExchange(Inst& i) {
  std::vector<fmi3Float64> x(md_.states + 1, 0.0);
  const double r = uniform();
  const std::size_t nx = !strict_ && chance(0.05) ? md_.states + 1 : md_.states;
  const bool badCount = nx != md_.states;
  if (r < 0.2 && attempt(i, kEventMode)) {
    if (check(&i, "fmi3EnterContinuousTimeMode", api_.fmi3EnterContinuousTimeMode(i.c),
              !(i.state & kEventMode)) <= 1)
      i.state = kContinuousTimeMode;
  } else if (r < 0.3 && attempt(i, kContinuousTimeMode)) {
    if (check(&i, "fmi3EnterEventMode", api_.fmi3EnterEventMode(i.c),
              !(i.state & kContinuousTimeMode)) <= 1)
      i.state = kEventMode;
  } else if (r < 0.35 && attempt(i, kEventMode)) {
    fmi3Boolean a, b, c, d, e;
    fmi3Float64 next;
    check(&i, "fmi3UpdateDiscreteStates",
          api_.fmi3UpdateDiscreteStates(i.c, &a, &b, &c, &d, &e, &next), !(i.state & kEventMode));
  } else if (r < 0.8 && attempt(i, kContinuousTimeMode | allowed::kStates)) {
    // one explicit Euler step of 1 ms, the importer's integrator in its simplest form; the
    // states and derivatives may be read in any state after initialization (and in Error)
    const unsigned read = allowed::kStates | kErrorState;
    const bool readRefused = !(i.state & read) || badCount;
    const bool ct = (i.state & kContinuousTimeMode) != 0;
    if (strict_ && (readRefused || !ct)) return;
    std::vector<fmi3Float64> dx(md_.states + 1, 0.0);
    if (check(&i, "fmi3GetContinuousStates", api_.fmi3GetContinuousStates(i.c, x.data(), nx),
              readRefused) > 1)
      return;
    if (check(&i, "fmi3GetContinuousStateDerivatives",
              api_.fmi3GetContinuousStateDerivatives(i.c, dx.data(), nx), readRefused) > 1)
      return;
    for (std::size_t k = 0; k < md_.states; ++k) x[k] += 1e-3 * dx[k];
    const bool nan = !strict_ && chance(0.05);
    if (nan) x[pick(md_.states)] = std::numeric_limits<double>::quiet_NaN();
    i.time += 1e-3;
    check(&i, "fmi3SetTime", api_.fmi3SetTime(i.c, i.time),
          !(i.state & (kEventMode | kContinuousTimeMode)));
    if (check(&i, "fmi3SetContinuousStates", api_.fmi3SetContinuousStates(i.c, x.data(), nx),
              !(i.state & kContinuousTimeMode) || badCount || nan) > 1)
      return;
    fmi3Boolean enter = false, end = false;
    check(&i, "fmi3CompletedIntegratorStep",
          api_.fmi3CompletedIntegratorStep(i.c, true, &enter, &end),
          !(i.state & kContinuousTimeMode));
  } else if (!strict_) {  // a co-simulation call on a Model Exchange instance
    fmi3Boolean a, b, c;
    fmi3Float64 last;
    check(&i, "fmi3DoStep (Model Exchange)",
          api_.fmi3DoStep(i.c, i.time, 1e-3, true, &a, &b, &c, &last), true);
  }
}

void Sequence::fmuState(Inst& i) {
  const double r = uniform();
  if (r < 0.35 || saved_.empty()) {
    Saved s{nullptr, i.state, i.time, i.me};
    if (check(&i, "fmi3GetFMUState", api_.fmi3GetFMUState(i.c, &s.s), false) <= 1)
      saved_.push_back(s);
  } else if (r < 0.65) {
    const Saved& s = saved_[pick(saved_.size())];
    // a Step Mode state into a Model Exchange instance, or the converse, must be refused
    const bool foreign = s.me != i.me && (s.state & (kStepMode | kEventMode | kContinuousTimeMode));
    if (strict_ && foreign) return;
    if (check(&i, "fmi3SetFMUState", api_.fmi3SetFMUState(i.c, s.s), foreign) <= 1)
      i.state = s.state, i.time = s.time;
  } else {
    Saved& s = saved_[pick(saved_.size())];
    std::size_t size = 0;
    if (check(&i, "fmi3SerializedFMUStateSize", api_.fmi3SerializedFMUStateSize(i.c, s.s, &size),
              false) > 1)
      return;
    std::vector<fmi3Byte> blob(size);
    if (check(&i, "fmi3SerializeFMUState", api_.fmi3SerializeFMUState(i.c, s.s, blob.data(), size),
              false) > 1)
      return;
    const bool damage = !strict_ && chance(0.3) && size > 0;
    if (damage) blob[pick(size)] ^= static_cast<fmi3Byte>(1 + pick(255));
    fmi3FMUState restored = nullptr;
    const int st = check(&i, std::string("fmi3DeserializeFMUState") + (damage ? " (damaged)" : ""),
                         api_.fmi3DeserializeFMUState(i.c, blob.data(), size, &restored), damage);
    if (st <= 1) saved_.push_back({restored, s.state, s.time, s.me});
  }
}

int run(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: fmi3_fuzz <unzipped FMU> [--sequences N] [--seed S] [--calls L] [--trace]\n");
    return 2;
  }
  const std::string dir = argv[1];
  long sequences = std::getenv("FREEFLOAT_FUZZ_SEQUENCES")
                       ? std::atol(std::getenv("FREEFLOAT_FUZZ_SEQUENCES"))
                       : 200;
  std::uint64_t seed = 1;
  int calls = 60;
  bool trace = false;
  for (int k = 2; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--trace")
      trace = true;
    else if (k + 1 < argc && a == "--sequences")
      sequences = std::atol(argv[++k]);
    else if (k + 1 < argc && a == "--seed")
      seed = std::strtoull(argv[++k], nullptr, 10);
    else if (k + 1 < argc && a == "--calls")
      calls = std::atoi(argv[++k]);
  }
  const Model md = readModel(dir);
  Api api(dir + "/binaries/x86_64-linux/" + md.identifier + ".so");
  for (long k = 0; k < sequences; ++k) {
    Sequence s(api, md, dir, seed + static_cast<std::uint64_t>(k), calls);
    if (!s.run(trace)) {
      std::fprintf(stderr, "fmi3_fuzz: %s: sequence --seed %llu failed: %s\n",
                   md.identifier.c_str(), static_cast<unsigned long long>(seed + k),
                   s.failure().c_str());
      for (const auto& line : s.log()) std::fprintf(stderr, "  %s\n", line.c_str());
      return 1;
    }
  }
  std::printf("fmi3_fuzz: %s: %ld sequences passed (%s)\n", md.identifier.c_str(), sequences,
              md.modelExchange ? "co-simulation and Model Exchange" : "co-simulation");
  return 0;
}

}  // namespace
}  // namespace ff::fuzz3

int main(int argc, char** argv) {
  try {
    return ff::fuzz3::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fmi3_fuzz: %s\n", e.what());
    return 2;
  }
}
