// fmi2me_fuzz: random FMI 2.0 Model Exchange call sequences against one FMU binary (the plant's
// dist/me/plant.fmu, DESIGN §19), checked against its own model of the FMI 2.0 Model Exchange
// state machine (FMI 2.0.x, section 3.2.3) written from the standard. Usage:
//   fmi2me_fuzz <unzipped FMU dir> [--sequences N] [--seed S] [--calls L] [--trace]
// A sequence fails when a call the standard forbids in the current state, or with arguments
// it must refuse (a wrong number of states, non-finite states, unknown value references,
// variables not settable there, a damaged serialized state, a co-simulation call), returns
// anything but fmi2Error; when any call returns fmi2Fatal or no fmi2Status; when fmi2Error comes
// without a message; and, in a sequence of legal calls only (a third of them), when any call
// returns fmi2Error.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fmi_api.hpp"
#include "model_description.hpp"

namespace ff::fuzz {
namespace {

enum MeState : unsigned {
  kInst = 1u << 0,
  kInit = 1u << 1,
  kEvent = 1u << 2,
  kCont = 1u << 3,
  kTerm = 1u << 4,
  kErr = 1u << 5,
};

struct MeApi {
  int (*enterEventMode)(fmi2Component) = nullptr;
  int (*newDiscreteStates)(fmi2Component, void*) = nullptr;  // fmi2EventInfo*
  int (*enterContinuousTimeMode)(fmi2Component) = nullptr;
  int (*completedIntegratorStep)(fmi2Component, fmi2Boolean, fmi2Boolean*, fmi2Boolean*) = nullptr;
  int (*setTime)(fmi2Component, fmi2Real) = nullptr;
  int (*setContinuousStates)(fmi2Component, const fmi2Real[], std::size_t) = nullptr;
  int (*getDerivatives)(fmi2Component, fmi2Real[], std::size_t) = nullptr;
  int (*getContinuousStates)(fmi2Component, fmi2Real[], std::size_t) = nullptr;
  explicit MeApi(void* h) {
    bind(h, enterEventMode, "fmi2EnterEventMode");
    bind(h, newDiscreteStates, "fmi2NewDiscreteStates");
    bind(h, enterContinuousTimeMode, "fmi2EnterContinuousTimeMode");
    bind(h, completedIntegratorStep, "fmi2CompletedIntegratorStep");
    bind(h, setTime, "fmi2SetTime");
    bind(h, setContinuousStates, "fmi2SetContinuousStates");
    bind(h, getDerivatives, "fmi2GetDerivatives");
    bind(h, getContinuousStates, "fmi2GetContinuousStates");
  }
  template <class F>
  static void bind(void* h, F& f, const char* name) {
    f = reinterpret_cast<F>(dlsym(h, name));
    if (!f) throw std::runtime_error(std::string("the FMU binary does not export ") + name);
  }
};

struct EventInfo {  // layout of fmi2EventInfo
  fmi2Boolean a, b, c, d, e;
  fmi2Real next;
};

class Sequence {
 public:
  Sequence(FmiApi& api, MeApi& me, const ModelDescription& md, std::size_t nx,
           const std::string& dir, std::uint64_t seed, int calls)
      : api_(api),
        me_(me),
        md_(md),
        nx_(nx),
        uri_("file://" + dir + "/resources"),
        rng_(seed),
        calls_(calls) {
    strict_ = seed % 3 == 0;
    chaos_ = strict_ ? 0.0 : 0.2;
    cb_.logger = &Sequence::logger;
    cb_.allocateMemory = std::calloc;
    cb_.freeMemory = std::free;
    cb_.componentEnvironment = this;
    for (const auto& v : md_.variables)
      if (v.type == VarType::Real) reals_.push_back(&v);
  }
  ~Sequence() {
    for (auto& s : saved_)
      if (c_) api_.freeFMUstate(c_, &s.first);
    if (c_) api_.freeInstance(c_);
  }
  bool run() {
    for (int k = 0; k < calls_ && failure_.empty(); ++k) step();
    return failure_.empty();
  }
  const std::string& failure() const { return failure_; }
  const std::vector<std::string>& log() const { return lines_; }

 private:
  double uniform() { return std::uniform_real_distribution<double>(0, 1)(rng_); }
  bool chance(double p) { return uniform() < p; }
  std::size_t pick(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }

  static void logger(void* env, fmi2String, int status, fmi2String, fmi2String message, ...) {
    auto* self = static_cast<Sequence*>(env);
    if (status == kError) ++self->errors_;
    if (message) self->last_ = message;
  }
  int check(const std::string& what, int s, bool mustError) {
    lines_.push_back(what + " -> " + std::to_string(s) + (s == kError ? "  [" + last_ + "]" : ""));
    if (s < kOK || s > kError) fail(what + " returned status " + std::to_string(s));
    if (mustError && s != kError) fail(what + " must be refused with fmi2Error");
    if (!mustError && strict_ && s == kError) fail(what + " is legal but failed: " + last_);
    if (s == kError && errors_ == 0) fail(what + " returned fmi2Error without a message");
    if (s == kError || mustError) state_ = kErr;
    errors_ = 0;
    last_.clear();
    return s;
  }
  void fail(const std::string& why) {
    if (failure_.empty()) failure_ = why;
  }
  bool attempt(unsigned mask) { return (state_ & mask) || chance(chaos_); }
  bool settable(const ScalarVariable& v) const {  // FMI 2.0 sections 2.2.7 and 3.2.3
    if (v.variability == "constant" || v.causality == "independent") return false;
    const bool input = v.causality == "input";
    if (state_ == kInst) return input || v.initial == "exact" || v.initial == "approx";
    if (state_ == kInit) return input || v.initial == "exact";
    if (state_ == kEvent)
      return input || (v.causality == "parameter" && v.variability == "tunable");
    if (state_ == kCont) return input;
    return false;
  }

  void step();
  void integrate();
  void values();
  void fmuState();

  FmiApi& api_;
  MeApi& me_;
  const ModelDescription& md_;
  std::size_t nx_;
  std::string uri_;
  std::mt19937_64 rng_;
  int calls_;
  bool strict_ = false;
  double chaos_ = 0;
  CallbackFunctions cb_{};
  fmi2Component c_ = nullptr;
  unsigned state_ = kInst;
  double time_ = 0.0;
  std::vector<const ScalarVariable*> reals_;
  std::vector<std::pair<fmi2FMUstate, unsigned>> saved_;
  std::vector<std::string> lines_;
  std::string failure_, last_;
  int errors_ = 0;
};

void Sequence::step() {
  if (!c_) {
    c_ = api_.instantiate("me", 0 /* fmi2ModelExchange */, md_.guid.c_str(), uri_.c_str(), &cb_, 0,
                          1);
    lines_.push_back(c_ ? "fmi2Instantiate -> instance" : "fmi2Instantiate -> NULL");
    if (!c_) fail("a valid fmi2Instantiate (fmi2ModelExchange) was refused: " + last_);
    state_ = kInst, time_ = 0.0;
    return;
  }
  const double r = uniform();
  if (r < 0.08 && attempt(kInst)) {
    if (check("fmi2SetupExperiment", api_.setupExperiment(c_, 0, 0, 0, 0, 0), !(state_ & kInst)) <=
            1 &&
        check("fmi2EnterInitializationMode", api_.enterInitializationMode(c_), !(state_ & kInst)) <=
            1)
      state_ = kInit;
  } else if (r < 0.16 && attempt(kInit)) {
    if (check("fmi2ExitInitializationMode", api_.exitInitializationMode(c_), !(state_ & kInit)) <=
        1)
      state_ = kEvent;
  } else if (r < 0.24 && attempt(kEvent)) {
    EventInfo info{};
    check("fmi2NewDiscreteStates", me_.newDiscreteStates(c_, &info), !(state_ & kEvent));
    if (info.a || info.b || info.c || info.d || info.e) fail("an event where the model has none");
    if (check("fmi2EnterContinuousTimeMode", me_.enterContinuousTimeMode(c_), !(state_ & kEvent)) <=
        1)
      state_ = kCont;
  } else if (r < 0.3 && attempt(kCont)) {
    if (check("fmi2EnterEventMode", me_.enterEventMode(c_), !(state_ & (kCont | kEvent))) <= 1)
      state_ = kEvent;
  } else if (r < 0.6) {
    integrate();
  } else if (r < 0.8) {
    values();
  } else if (r < 0.92) {
    fmuState();
  } else if (r < 0.95 && attempt(kEvent | kCont)) {
    if (check("fmi2Terminate", api_.terminate(c_), !(state_ & (kEvent | kCont))) <= 1)
      state_ = kTerm;
  } else if (r < 0.98) {
    if (check("fmi2Reset", api_.reset(c_), false) <= 1) state_ = kInst, time_ = 0.0;
  } else if (!strict_) {
    check("fmi2DoStep (Model Exchange)", api_.doStep(c_, time_, 1e-3, 1), true);
  }
}

void Sequence::integrate() {  // one explicit Euler step of 1 ms
  if (!attempt(kCont)) return;
  const std::size_t n = !strict_ && chance(0.05) ? nx_ + 1 : nx_;
  std::vector<fmi2Real> x(nx_ + 1), dx(nx_ + 1);
  const bool read = (state_ & (kInit | kEvent | kCont | kTerm | kErr)) && n == nx_;
  const int a = check("fmi2GetContinuousStates", me_.getContinuousStates(c_, x.data(), n),
                      !read && !(state_ & (kInit | kTerm | kErr)));
  const int b = check("fmi2GetDerivatives", me_.getDerivatives(c_, dx.data(), n),
                      !read && !(state_ & (kInit | kTerm | kErr)));
  if (a > 1 || b > 1) return;
  for (std::size_t k = 0; k < nx_; ++k) x[k] += 1e-3 * dx[k];
  const bool nan = !strict_ && chance(0.05);
  if (nan) x[pick(nx_)] = std::numeric_limits<double>::quiet_NaN();
  time_ += 1e-3;
  check("fmi2SetTime", me_.setTime(c_, time_), !(state_ & (kEvent | kCont)));
  if (check("fmi2SetContinuousStates", me_.setContinuousStates(c_, x.data(), n),
            !(state_ & kCont) || nan || n != nx_) > 1)
    return;
  fmi2Boolean enter = 0, end = 0;
  check("fmi2CompletedIntegratorStep", me_.completedIntegratorStep(c_, 1, &enter, &end),
        !(state_ & kCont));
  if (enter || end) fail("fmi2CompletedIntegratorStep asked for an event or the end");
}

void Sequence::values() {
  const ScalarVariable& v = *reals_[pick(reals_.size())];
  fmi2ValueReference vr = v.vr;
  const bool unknown = !strict_ && chance(0.05);
  if (unknown) vr = 4000000000u;
  double x = v.hasStart ? v.start : 0.0;
  if (chance(0.5)) {
    const unsigned get = kInit | kEvent | kCont | kTerm | kErr;
    if (strict_ && !(state_ & get)) return;
    const int s =
        check("fmi2GetReal " + v.name, api_.getReal(c_, &vr, 1, &x), !(state_ & get) || unknown);
    if (s <= 1 && !std::isfinite(x)) fail("fmi2GetReal " + v.name + " is not finite");
  } else {
    const bool refused = !settable(v) || unknown;
    if (strict_ && refused) return;
    check("fmi2SetReal " + v.name, api_.setReal(c_, &vr, 1, &x), refused);
  }
}

void Sequence::fmuState() {
  if (saved_.empty() || chance(0.3)) {
    fmi2FMUstate s = nullptr;
    if (check("fmi2GetFMUstate", api_.getFMUstate(c_, &s), false) <= 1)
      saved_.push_back({s, state_});
    return;
  }
  auto& s = saved_[pick(saved_.size())];
  if (chance(0.5)) {
    if (check("fmi2SetFMUstate", api_.setFMUstate(c_, s.first), false) <= 1) state_ = s.second;
    return;
  }
  std::size_t size = 0;
  if (check("fmi2SerializedFMUstateSize", api_.serializedFMUstateSize(c_, s.first, &size), false) >
      1)
    return;
  std::vector<fmi2Byte> blob(size);
  if (check("fmi2SerializeFMUstate", api_.serializeFMUstate(c_, s.first, blob.data(), size),
            false) > 1)
    return;
  const bool damage = !strict_ && chance(0.3) && size > 0;
  if (damage) blob[pick(size)] ^= static_cast<fmi2Byte>(1 + pick(127));
  fmi2FMUstate restored = nullptr;
  if (check("fmi2DeSerializeFMUstate", api_.deSerializeFMUstate(c_, blob.data(), size, &restored),
            damage) <= 1)
    saved_.push_back({restored, s.second});
}

int run(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: fmi2me_fuzz <unzipped FMU> [--sequences N] [--seed S] [--calls L]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const char* env = std::getenv("FREEFLOAT_FUZZ_SEQUENCES");
  long sequences = env ? std::atol(env) : 200;
  std::uint64_t seed = 1;
  int calls = 60;
  bool trace = false;
  for (int k = 2; k < argc; ++k) {
    if (std::string(argv[k]) == "--trace") trace = true;
  }
  for (int k = 2; k + 1 < argc; k += 2) {
    const std::string a = argv[k];
    if (a == "--sequences") sequences = std::atol(argv[k + 1]);
    if (a == "--seed") seed = std::strtoull(argv[k + 1], nullptr, 10);
    if (a == "--calls") calls = std::atoi(argv[k + 1]);
  }
  const ModelDescription md = readModelDescription(dir);
  std::size_t nx = 0;
  for (const auto& v : md.variables) nx += v.name.rfind("der(", 0) == 0;
  FmiApi api(dir + "/binaries/linux64/" + md.modelIdentifier + ".so");
  MeApi me(api.handle);
  for (long k = 0; k < sequences; ++k) {
    Sequence s(api, me, md, nx, dir, seed + static_cast<std::uint64_t>(k), calls);
    const bool passed = s.run();
    if (trace)
      for (const auto& line : s.log()) std::fprintf(stderr, "  %s\n", line.c_str());
    if (!passed) {
      std::fprintf(stderr, "fmi2me_fuzz: %s: sequence --seed %llu failed: %s\n",
                   md.modelIdentifier.c_str(), static_cast<unsigned long long>(seed + k),
                   s.failure().c_str());
      for (const auto& line : s.log()) std::fprintf(stderr, "  %s\n", line.c_str());
      return 1;
    }
  }
  std::printf("fmi2me_fuzz: %s: %ld sequences passed (Model Exchange, %zu states)\n",
              md.modelIdentifier.c_str(), sequences, nx);
  return 0;
}

}  // namespace
}  // namespace ff::fuzz

int main(int argc, char** argv) {
  try {
    return ff::fuzz::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fmi2me_fuzz: %s\n", e.what());
    return 2;
  }
}
