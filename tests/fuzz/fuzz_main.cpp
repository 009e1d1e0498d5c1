// fmi_fuzz: random FMI 2.0 call sequences against one FMU binary (dlopen), checked against the
// oracle of oracle.hpp. Usage:
//   fmi_fuzz <unzipped FMU dir> [--sequences N] [--seed S] [--calls L] [--trace]
//   fmi_fuzz <unzipped FMU dir> --cycles N   (plain life cycles, for valgrind)
// Sequence k runs from seed S + k (S = 1, N = $FREEFLOAT_FUZZ_SEQUENCES or 200 by default),
// so `--seed S+k --sequences 1 --trace` replays it call by call. A sequence fails when
//   - a call the standard forbids in the current state, or with arguments it must refuse
//     (NaN/Inf values, unknown or wrong-typed value references, variables not settable there,
//     h <= 0, a time that is not the instance time, a truncated or corrupted serialized
//     state, a status kind outside the enumeration, NULL pointers), returns anything but
//     fmi2Error;
//   - any call returns fmi2Fatal, fmi2Pending or a value that is no fmi2Status;
//   - a value read with fmi2OK/fmi2Warning is not finite;
//   - an fmi2Error comes without an error message, or a message is not one line;
//   - a valid fmi2Instantiate returns NULL or an invalid one returns an instance.
// The failing sequence's calls are printed, and the process exits with 1. Built with the
// sanitizers (FREEFLOAT_SANITIZE), a sanitizer report prints the sequence so far and aborts.
#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fmi_api.hpp"
#include "model_description.hpp"
#include "oracle.hpp"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

namespace ff::fuzz {
namespace {

const char* statusName(int s) {
  static const char* names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
  return s >= 0 && s <= 5 ? names[s] : "not-a-status";
}

std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

enum class Expect { Any, Error };

struct Stats {
  long sequences = 0, calls = 0, mustError = 0, okSteps = 0, failedSteps = 0;
  long statuses[6] = {};
};

/// One random sequence: its instances, saved FMU states and serialized buffers.
class Sequence {
 public:
  Sequence(FmiApi& api, const ModelDescription& md, const std::string& dir, std::uint64_t seed,
           int calls, Stats& stats)
      : api_(api),
        md_(md),
        location_("file://" + dir + "/resources"),
        rng_(seed),
        calls_(calls),
        st_(stats) {
    callbacks_.logger = &Sequence::logger;
    callbacks_.allocateMemory = std::calloc;
    callbacks_.freeMemory = std::free;
    callbacks_.stepFinished = nullptr;
    callbacks_.componentEnvironment = this;
    const double r = uniform();  // how often a call is chosen at random, legal or not
    chaos_ = r < 0.4 ? 0.02 : r < 0.7 ? 0.1 : r < 0.9 ? 0.3 : 1.0;
  }

  bool run() {
    for (int k = 0; k < calls_ && failure_.empty(); ++k) step();
    cleanUp();
    return failure_.empty();
  }
  const std::string& failure() const { return failure_; }
  const std::vector<std::string>& trace() const { return trace_; }
  static Sequence* current;
  static bool stream;  ///< --trace: print each call as it returns (a hang shows where)

 private:
  struct Inst {
    fmi2Component c = nullptr;
    std::string name;
    Record rec;
    bool errorsLogged = true;  ///< until the importer switches logStatusError off
  };
  struct Saved {
    fmi2FMUstate s = nullptr;
    Record rec;
  };
  struct Buffer {
    std::vector<char> bytes;
    Record rec;
  };

  // ------------------------------------------------------------------ randomness
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }
  bool chance(double p) { return uniform() < p; }
  std::size_t pick(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(rng_); }

  double special() {
    static const double values[] = {std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    1e308,
                                    -1e308,
                                    std::numeric_limits<double>::max(),
                                    std::numeric_limits<double>::denorm_min(),
                                    -std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::min(),
                                    1e20,
                                    -1e20,
                                    0.0,
                                    -0.0};
    return values[pick(sizeof values / sizeof values[0])];
  }
  /// A value for v: mostly near its start (stepping goes on), sometimes absurd.
  double realValue(const ScalarVariable& v) {
    if (chance(chaos_ < 0.05 ? 0.01 : 0.1)) return special();
    const double s = v.hasStart ? v.start : 0.0;
    if (v.causality == "parameter" || chance(0.3))
      return chance(0.8) ? s : s * (1 + 0.01 * normal());
    return s + normal() * std::max(0.1 * std::fabs(s), 0.5);
  }

  // ------------------------------------------------------------------ checking
  static void logger(void* env, fmi2String, int status, fmi2String, fmi2String message, ...) {
    auto* self = static_cast<Sequence*>(env);
    if (self != current) {  // componentEnvironment must come back unchanged
      std::fprintf(stderr, "fmi_fuzz: logger called with a foreign componentEnvironment\n");
      std::abort();
    }
    char text[2048] = "";
    if (message) {
      va_list args;
      va_start(args, message);
      std::vsnprintf(text, sizeof text, message, args);
      va_end(args);
    }
    if (status == kError) ++self->errorLogs_;
    if (!message || !*text) self->badLog_ = "an empty log message";
    if (std::strchr(text, '\n')) self->badLog_ = std::string("a message of several lines: ") + text;
    self->lastLog_ = text;
  }

  void note(const std::string& line) {
    trace_.push_back(line);
    if (stream) std::fprintf(stderr, "  %4zu  %s\n", trace_.size(), line.c_str());
  }

  void fail(const std::string& why) {
    if (failure_.empty()) failure_ = why;
  }

  /// Checks status s of the call just made (described by what) on instance inst (may be
  /// null); returns s. Must-error calls and Error statuses move the oracle to Error.
  int check(Inst* inst, const std::string& what, int s, Expect e) {
    ++st_.calls;
    if (s >= 0 && s <= 5) ++st_.statuses[s];
    std::string line =
        (inst ? inst->name + " " : std::string("- ")) + what + " -> " + statusName(s);
    if (s == kError && !lastLog_.empty()) line += "  [" + lastLog_ + "]";
    note(line);
    if (s < kOK || s > kError)
      fail(what + " returned " + statusName(s) + " (" + std::to_string(s) + ")");
    if (e == Expect::Error) {
      ++st_.mustError;
      if (s != kError) fail(what + " must be refused with fmi2Error, got " + statusName(s));
    }
    if (s == kError && inst && inst->errorsLogged && errorLogs_ == 0)
      fail(what + " returned fmi2Error without a message");
    if (!badLog_.empty()) fail(what + " logged " + badLog_);
    if (inst && (s == kError || e == Expect::Error)) inst->rec.state = kErrorState;
    errorLogs_ = 0;
    badLog_.clear();
    lastLog_.clear();
    return s;
  }

  /// Expect::Error when the instance's state forbids the call (mask), else e.
  static Expect inState(const Inst& i, unsigned mask, Expect e) {
    return (i.rec.state & mask) ? e : Expect::Error;
  }

  bool legal(const Inst& i, unsigned mask) const { return (i.rec.state & mask) != 0; }

  // ------------------------------------------------------------------ the calls
  void step();
  void instantiate();
  void freeInstance(std::size_t k);
  void setup(Inst& i);
  void simple(Inst& i, int which);
  void setValues(Inst& i, bool sensible);
  void getValues(Inst& i);
  void doStep(Inst& i, bool sensible);
  void stateCall(Inst& i);
  void statusCall(Inst& i);
  void misc(Inst& i);
  void nullInstance();
  void cleanUp();

  std::vector<unsigned> realVrs(bool settableOnly, unsigned state, VarType type);

  FmiApi& api_;
  const ModelDescription& md_;
  std::string location_;
  std::mt19937_64 rng_;
  int calls_;
  Stats& st_;
  double chaos_ = 0.0;
  CallbackFunctions callbacks_{};
  std::vector<Inst> insts_;
  std::vector<Saved> saved_;
  std::vector<Buffer> buffers_;
  std::vector<std::string> trace_;
  std::string failure_, badLog_, lastLog_;
  int errorLogs_ = 0, serial_ = 0;
};

Sequence* Sequence::current = nullptr;
bool Sequence::stream = false;

std::vector<unsigned> Sequence::realVrs(bool settableOnly, unsigned state, VarType type) {
  std::vector<unsigned> out;
  for (const auto& v : md_.variables)
    if (v.type == type && (!settableOnly || settable(v, state))) out.push_back(v.vr);
  return out;
}

void Sequence::step() {
  if (insts_.empty() || (insts_.size() < 3 && chance(0.02))) return instantiate();
  if (chance(0.01)) return nullInstance();
  const std::size_t k = pick(insts_.size());
  Inst& i = insts_[k];
  if (chance(chaos_)) {  // any call, any arguments
    switch (pick(12)) {
      case 0:
        return freeInstance(k);
      case 1:
        return setup(i);
      case 2:
        return simple(i, static_cast<int>(pick(4)));
      case 3:
      case 4:
        return setValues(i, false);
      case 5:
        return getValues(i);
      case 6:
      case 7:
        return doStep(i, false);
      case 8:
        return stateCall(i);
      case 9:
        return statusCall(i);
      default:
        return misc(i);
    }
  }
  // A sensible next call for the state: lets sequences reach stepping and stay there.
  const double r = uniform();
  switch (i.rec.state) {
    case kInstantiated:
      if (r < 0.3) return setup(i);
      if (r < 0.45) return setValues(i, true);
      return simple(i, 0);  // enter initialization mode
    case kInitializationMode:
      if (r < 0.2) return setValues(i, true);
      if (r < 0.35) return getValues(i);
      return simple(i, 1);  // exit
    case kStepComplete:
      if (r < 0.55) return doStep(i, true);
      if (r < 0.7) return setValues(i, true);
      if (r < 0.8) return getValues(i);
      if (r < 0.93) return stateCall(i);
      if (r < 0.96) return statusCall(i);
      return simple(i, r < 0.98 ? 2 : 3);  // terminate or reset
    default:                               // StepFailed, Terminated, Error
      if (r < 0.35) return simple(i, 3);
      if (r < 0.55) return getValues(i);
      if (r < 0.8) return stateCall(i);
      if (r < 0.9) return statusCall(i);
      return freeInstance(k);
  }
}

/// resources/parameters.txt of the FMU under test ("" if it has none) and a scratch folder
/// where damaged copies of it are written: every truncation, single-bit flip, removal, huge
/// count or other joint count (huge, or another the binary takes: its table is another) of a
/// valid file must make fmi2Instantiate refuse (fmu/common parameter_file).
std::string g_resource, g_scratch;

void loadResource(const std::string& dir) {
  std::FILE* f = std::fopen((dir + "/resources/parameters.txt").c_str(), "rb");
  if (!f) return;
  char buf[4096];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) g_resource.append(buf, got);
  std::fclose(f);
  char templ[] = "/tmp/fmi_fuzz_resources_XXXXXX";
  if (!mkdtemp(templ)) throw std::runtime_error("mkdtemp failed");
  g_scratch = templ;
}

void removeScratch() {
  if (g_scratch.empty()) return;
  std::remove((g_scratch + "/parameters.txt").c_str());
  rmdir(g_scratch.c_str());
}

/// Writes a damaged copy of g_resource into g_scratch; returns what was done to it.
std::string damageResource(std::mt19937_64& rng) {
  std::string text = g_resource;
  const std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng);
  std::string what;
  const std::size_t joints = text.find("\njoints ");
  int kind = std::uniform_int_distribution<int>(0, 4)(rng);
  if (kind == 3 && joints == std::string::npos) kind = 4;  // no joints line: removed instead
  switch (kind) {
    case 0:
      text.resize(at);
      what = "truncated to " + std::to_string(at) + " bytes";
      break;
    case 1: {
      const int bit = std::uniform_int_distribution<int>(0, 7)(rng);
      text[at] = static_cast<char>(text[at] ^ (1 << bit));
      what = "bit " + std::to_string(bit) + " of byte " + std::to_string(at) + " flipped";
      break;
    }
    case 2: {
      const std::size_t c = text.find("\ncount ");
      const std::size_t e = text.find('\n', c + 1);
      text.replace(c + 7, e - c - 7, "4294967295");
      what = "count 4294967295";
      break;
    }
    case 3: {
      const std::size_t e = text.find('\n', joints + 1);
      const int n = std::atoi(text.c_str() + joints + 8);
      const char* counts[] = {"4294967295", "-1", "0"};
      const int pick = std::uniform_int_distribution<int>(0, 4)(rng);
      const std::string value = pick < 3 ? counts[pick] : std::to_string(pick == 3 ? n + 1 : n - 1);
      text.replace(joints + 8, e - joints - 8, value);
      what = "joints " + value;
      break;
    }
    default:
      std::remove((g_scratch + "/parameters.txt").c_str());
      return "removed";
  }
  std::FILE* f = std::fopen((g_scratch + "/parameters.txt").c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + g_scratch + "/parameters.txt");
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  return what;
}

void Sequence::instantiate() {
  const double r = uniform();
  std::string guid = md_.guid, name = "i" + std::to_string(serial_++);
  std::string location = location_, damage;
  int type = 1;  // fmi2CoSimulation
  bool valid = true;
  if (r < 0.03 && !g_resource.empty()) {
    damage = damageResource(rng_);
    location = "file://" + g_scratch;
    valid = false;
  } else if (r < 0.04) {
    guid[1] = guid[1] == 'a' ? 'b' : 'a';
    valid = false;
  } else if (r < 0.06) {
    type = 0;  // model exchange: not supported
    valid = false;
  } else if (r < 0.08) {
    name.clear();
    valid = false;
  }
  lastLog_.clear();
  fmi2Component c = api_.instantiate(name.c_str(), type, guid.c_str(), location.c_str(),
                                     &callbacks_, fmi2False, chance(0.3) ? fmi2True : fmi2False);
  const std::string what = "fmi2Instantiate(\"" + name + "\", type " + std::to_string(type) +
                           (guid == md_.guid ? "" : ", wrong GUID") +
                           (damage.empty() ? "" : ", resource " + damage) + ")";
  note("- " + what + " -> " + (c ? "instance" : "NULL") +
       (lastLog_.empty() ? "" : "  [" + lastLog_ + "]"));
  ++st_.calls;
  if (valid && !c) fail(what + " returned NULL: " + lastLog_);
  if (!valid && c) fail(what + " must return NULL, got an instance");
  if (!badLog_.empty()) fail(what + " logged " + badLog_);
  badLog_.clear();
  lastLog_.clear();
  errorLogs_ = 0;
  if (c && valid) insts_.push_back(Inst{c, name, Record{}});
  if (c && !valid) api_.freeInstance(c);
}

void Sequence::freeInstance(std::size_t k) {
  Inst& i = insts_[k];
  api_.freeInstance(i.c);
  note(i.name + " fmi2FreeInstance");
  ++st_.calls;
  insts_.erase(insts_.begin() + static_cast<long>(k));
}

void Sequence::setup(Inst& i) {
  const double starts[] = {0.0, 0.0, 0.5, -1.0, 100.0};
  double start = starts[pick(5)];
  bool stopDefined = chance(0.4), tolDefined = chance(0.3);
  double stop = start + (chance(0.5) ? 10.0 : 0.05), tol = 1e-6;
  bool invalid = false;
  if (chance(0.15)) {
    switch (pick(3)) {
      case 0:
        start = special();
        break;
      case 1:
        stopDefined = true;
        stop = start - 1.0;
        break;
      default:
        tolDefined = true;
        tol = chance(0.5) ? -1.0 : 0.0;
    }
  }
  invalid =
      !std::isfinite(start) || (stopDefined && !(stop >= start)) || (tolDefined && !(tol > 0));
  const int s = check(&i,
                      "fmi2SetupExperiment(tol " + (tolDefined ? num(tol) : "-") + ", start " +
                          num(start) + ", stop " + (stopDefined ? num(stop) : "-") + ")",
                      api_.setupExperiment(i.c, tolDefined, tol, start, stopDefined, stop),
                      inState(i, allowed::kSetupExperiment, invalid ? Expect::Error : Expect::Any));
  if (s <= kWarning) {
    i.rec.startTime = i.rec.time = start;
    i.rec.stopDefined = stopDefined;
    i.rec.stopTime = stop;
  }
}

// 0 enter initialization, 1 exit, 2 terminate, 3 reset
void Sequence::simple(Inst& i, int which) {
  static const char* names[] = {"fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
                                "fmi2Terminate", "fmi2Reset"};
  static const unsigned masks[] = {allowed::kEnterInit, allowed::kExitInit, allowed::kTerminate,
                                   allowed::kNotInProgress};
  static const unsigned next[] = {kInitializationMode, kStepComplete, kTerminated, kInstantiated};
  int (*const fns[])(fmi2Component) = {api_.enterInitializationMode, api_.exitInitializationMode,
                                       api_.terminate, api_.reset};
  const int s = check(&i, names[which], fns[which](i.c), inState(i, masks[which], Expect::Any));
  if (s <= kWarning) {
    i.rec.state = next[which];
    if (which == 3) i.rec = Record{};
  }
}

void Sequence::setValues(Inst& i, bool sensible) {
  const double r = uniform();
  const VarType type = sensible || r < 0.7 ? VarType::Real
                       : r < 0.85          ? VarType::Integer
                                           : VarType::Boolean;
  std::vector<unsigned> pool = realVrs(sensible, i.rec.state, type);
  if (type == VarType::Integer)
    for (unsigned vr : realVrs(sensible, i.rec.state, VarType::Enumeration)) pool.push_back(vr);
  if (sensible && i.rec.state == kStepComplete) {  // inputs only while stepping
    std::vector<unsigned> inputs;
    for (unsigned vr : pool)
      if (md_.variables[vr].causality == "input") inputs.push_back(vr);
    pool = inputs;
  }
  if (pool.empty()) pool = realVrs(false, i.rec.state, type);
  const std::size_t n = pool.empty() ? 0 : 1 + pick(std::min<std::size_t>(pool.size(), 8));
  std::vector<unsigned> vrs;
  std::vector<double> reals;
  std::vector<int> ints;
  bool invalid = false, nullArray = false;
  for (std::size_t k = 0; k < n; ++k) {
    unsigned vr = pool[pick(pool.size())];
    if (!sensible && chance(0.05)) vr = static_cast<unsigned>(md_.variables.size() + pick(1000));
    if (!sensible && chance(0.05)) vr = static_cast<unsigned>(pick(md_.variables.size()));
    vrs.push_back(vr);
    if (vr >= md_.variables.size()) {
      invalid = true;
      reals.push_back(0);
      ints.push_back(0);
      continue;
    }
    const ScalarVariable& v = md_.variables[vr];
    const bool typeOk =
        v.type == type || (type == VarType::Integer && v.type == VarType::Enumeration);
    if (!typeOk || !settable(v, i.rec.state)) invalid = true;
    const double x = realValue(v);
    reals.push_back(x);
    if (type == VarType::Real && !std::isfinite(x)) invalid = true;
    int iv = v.hasStart ? static_cast<int>(v.start) : 0;
    if (!sensible && chance(0.3)) iv = static_cast<int>(rng_());
    if (v.type == VarType::Enumeration && (iv < 1 || iv > v.enumItems)) invalid = true;
    ints.push_back(iv);
  }
  if (!sensible && n > 0 && chance(0.03)) nullArray = true;
  std::string what = std::string(type == VarType::Real      ? "fmi2SetReal("
                                 : type == VarType::Integer ? "fmi2SetInteger("
                                                            : "fmi2SetBoolean(");
  for (std::size_t k = 0; k < n; ++k)
    what += (k ? ", " : "") + std::to_string(vrs[k]) + "=" +
            (type == VarType::Real ? num(reals[k]) : std::to_string(ints[k]));
  what += nullArray ? ", values NULL)" : ")";
  const Expect e = inState(i, allowed::kSet, invalid || nullArray ? Expect::Error : Expect::Any);
  int s;
  if (type == VarType::Real) {
    s = api_.setReal(i.c, vrs.data(), n, nullArray ? nullptr : reals.data());
  } else if (type == VarType::Integer) {
    s = api_.setInteger(i.c, vrs.data(), n, nullArray ? nullptr : ints.data());
  } else {
    s = api_.setBoolean(i.c, vrs.data(), n, nullArray ? nullptr : ints.data());
  }
  check(&i, what, s, e);
}

void Sequence::getValues(Inst& i) {
  const double r = uniform();
  const VarType type = r < 0.75 ? VarType::Real : r < 0.9 ? VarType::Integer : VarType::Boolean;
  std::vector<unsigned> pool = realVrs(false, 0, type);
  if (type == VarType::Integer)
    for (unsigned vr : realVrs(false, 0, VarType::Enumeration)) pool.push_back(vr);
  std::vector<unsigned> vrs;
  bool invalid = false;
  const std::size_t n = pool.empty() ? 0 : 1 + pick(std::min<std::size_t>(pool.size(), 40));
  for (std::size_t k = 0; k < n; ++k) vrs.push_back(pool[pick(pool.size())]);
  if (chance(chaos_ * 0.3) && !md_.variables.empty()) {  // unknown or wrong-typed reference
    vrs.push_back(chance(0.5) ? static_cast<unsigned>(md_.variables.size() + pick(100))
                              : static_cast<unsigned>(pick(md_.variables.size())));
    const unsigned vr = vrs.back();
    const bool ok = vr < md_.variables.size() &&
                    (md_.variables[vr].type == type ||
                     (type == VarType::Integer && md_.variables[vr].type == VarType::Enumeration));
    invalid = !ok;
  }
  const std::size_t m = vrs.size();
  std::vector<double> reals(m, 0.0);
  std::vector<int> ints(m, 0);
  std::string what = type == VarType::Real      ? "fmi2GetReal("
                     : type == VarType::Integer ? "fmi2GetInteger("
                                                : "fmi2GetBoolean(";
  for (std::size_t k = 0; k < m; ++k) what += (k ? "," : "") + std::to_string(vrs[k]);
  what += ")";
  const Expect e = inState(i, allowed::kGet, invalid ? Expect::Error : Expect::Any);
  int s;
  if (type == VarType::Real)
    s = api_.getReal(i.c, vrs.data(), m, reals.data());
  else if (type == VarType::Integer)
    s = api_.getInteger(i.c, vrs.data(), m, ints.data());
  else
    s = api_.getBoolean(i.c, vrs.data(), m, ints.data());
  check(&i, what, s, e);
  if (type == VarType::Real && (s == kOK || s == kWarning))
    for (std::size_t k = 0; k < m; ++k)
      if (!std::isfinite(reals[k]))
        fail(what + " returned " + num(reals[k]) + " for vr " + std::to_string(vrs[k]) + " ('" +
             md_.variables[vrs[k]].name + "') with fmi2" + statusName(s));
}

void Sequence::doStep(Inst& i, bool sensible) {
  static const double steps[] = {1e-3, 1e-3, 1e-3, 1e-2, 0.1, 2e-4};
  double t = i.rec.time, h = steps[pick(6)];
  if (i.rec.stopDefined && t + h > i.rec.stopTime && sensible) h = i.rec.stopTime - t;
  if (!sensible) {
    switch (pick(8)) {
      case 0:
        h = chance(0.5) ? 0.0 : -1e-3;
        break;
      case 1:
        h = special();
        break;
      case 2:
        t = i.rec.time - (chance(0.5) ? h : 1.0);  // time going backwards
        break;
      case 3:
        t = i.rec.time + 0.5 * h;
        break;
      case 4:
        t = special();
        break;
      default:
        break;
    }
  }
  const bool invalid = stepIsInvalid(i.rec, t, h);
  const Expect e = inState(i, allowed::kDoStep, invalid ? Expect::Error : Expect::Any);
  const bool wasStepping = legal(i, allowed::kDoStep);
  const int s = check(&i, "fmi2DoStep(" + num(t) + ", " + num(h) + ")",
                      api_.doStep(i.c, t, h, chance(0.5) ? fmi2True : fmi2False), e);
  if (!wasStepping || invalid) return;
  if (s <= kWarning) {
    // A t within rounding of the instance time was accepted: from now on the instance's time
    // is the importer's t + h (FMI 2.0: the master's communication points are the reference).
    ++st_.okSteps;
    i.rec.time = t + h;
  } else {
    ++st_.failedSteps;
    if (s == kDiscard) i.rec.state = kStepFailed;
  }
}

void Sequence::stateCall(Inst& i) {
  const unsigned mask = allowed::kNotInProgress;
  const double r = uniform();
  if (r < 0.3 || saved_.empty()) {  // get: a new state, or overwrite one
    const bool overwrite = !saved_.empty() && chance(0.2);
    Saved* into = overwrite ? &saved_[pick(saved_.size())] : nullptr;
    fmi2FMUstate s = into ? into->s : nullptr;
    const bool nullPtr = chance(chaos_ * 0.1);
    const int st = check(&i, overwrite ? "fmi2GetFMUstate(overwrite)" : "fmi2GetFMUstate(new)",
                         api_.getFMUstate(i.c, nullPtr ? nullptr : &s),
                         inState(i, mask, nullPtr ? Expect::Error : Expect::Any));
    if (st <= kWarning && !nullPtr) {
      if (into) {
        into->rec = i.rec;
      } else {
        saved_.push_back(Saved{s, i.rec});
      }
    }
    return;
  }
  const std::size_t k = pick(saved_.size());
  Saved& sv = saved_[k];
  if (r < 0.5) {
    const Record rec = sv.rec;
    const bool nullState = chance(chaos_ * 0.1);
    const int st = check(&i, "fmi2SetFMUstate(#" + std::to_string(k) + ")",
                         api_.setFMUstate(i.c, nullState ? nullptr : sv.s),
                         inState(i, mask, nullState ? Expect::Error : Expect::Any));
    if (st <= kWarning && !nullState) i.rec = rec;
    return;
  }
  if (r < 0.6) {
    const int st = check(&i, "fmi2FreeFMUstate(#" + std::to_string(k) + ")",
                         api_.freeFMUstate(i.c, &sv.s), inState(i, mask, Expect::Any));
    if (st <= kWarning) saved_.erase(saved_.begin() + static_cast<long>(k));
    return;
  }
  if (r < 0.8) {  // size and serialize, right or wrong size
    std::size_t size = 0;
    int st = check(&i, "fmi2SerializedFMUstateSize(#" + std::to_string(k) + ")",
                   api_.serializedFMUstateSize(i.c, sv.s, &size), inState(i, mask, Expect::Any));
    if (st > kWarning) return;
    const long delta = chance(0.1) ? (chance(0.5) ? -1 : 1) : 0;
    std::vector<char> bytes(size + (delta > 0 ? 1 : 0));
    const std::size_t given = size + static_cast<std::size_t>(delta);
    st = check(&i,
               "fmi2SerializeFMUstate(#" + std::to_string(k) + ", size " + std::to_string(given) +
                   " of " + std::to_string(size) + ")",
               api_.serializeFMUstate(i.c, sv.s, bytes.data(), given),
               inState(i, mask, delta ? Expect::Error : Expect::Any));
    if (st <= kWarning && !delta) buffers_.push_back(Buffer{bytes, sv.rec});
    return;
  }
  // deserialize: intact, truncated, padded, a flipped bit, or garbage
  std::vector<char> bytes;
  Record rec;
  std::string how = "intact";
  bool invalid = false;
  if (!buffers_.empty()) {
    const Buffer& b = buffers_[pick(buffers_.size())];
    bytes = b.bytes;
    rec = b.rec;
  }
  const double q = uniform();
  if (bytes.empty() || q < 0.1) {
    bytes.assign(pick(300), static_cast<char>(pick(256)));
    how = "garbage";
    invalid = true;
  } else if (q < 0.35) {
    bytes.resize(pick(bytes.size()));
    how = "truncated to " + std::to_string(bytes.size());
    invalid = true;
  } else if (q < 0.45) {
    bytes.push_back('\0');
    how = "padded";
    invalid = true;
  } else if (q < 0.7) {
    const std::size_t pos = pick(bytes.size());
    bytes[pos] = static_cast<char>(bytes[pos] ^ (1 << pick(8)));
    how = "bit flipped at " + std::to_string(pos);
    invalid = true;
  }
  const bool overwrite = chance(0.2);
  fmi2FMUstate s = overwrite ? sv.s : nullptr;
  const int st = check(
      &i,
      "fmi2DeSerializeFMUstate(" + how + (overwrite ? ", into #" + std::to_string(k) : "") + ")",
      api_.deSerializeFMUstate(i.c, bytes.data(), bytes.size(), &s),
      inState(i, mask, invalid ? Expect::Error : Expect::Any));
  if (st <= kWarning) {
    if (overwrite)
      sv.rec = rec;
    else
      saved_.push_back(Saved{s, rec});
  }
}

void Sequence::statusCall(Inst& i) {
  int kind = static_cast<int>(pick(4));
  if (chance(0.3)) kind = chance(0.5) ? 4 + static_cast<int>(pick(100)) : -1;
  const bool invalid = kind < 0 || kind > 3;
  const Expect e = inState(i, allowed::kStatus, invalid ? Expect::Error : Expect::Any);
  const std::string k = "(kind " + std::to_string(kind) + ")";
  int is = 0;
  double rs = 0;
  fmi2String ss = nullptr;
  switch (pick(5)) {
    case 0:
      check(&i, "fmi2GetStatus" + k, api_.getStatus(i.c, kind, &is), e);
      break;
    case 1: {
      const int s = check(&i, "fmi2GetRealStatus" + k, api_.getRealStatus(i.c, kind, &rs), e);
      if (s <= kWarning && !std::isfinite(rs)) fail("fmi2GetRealStatus returned " + num(rs));
      break;
    }
    case 2:
      check(&i, "fmi2GetIntegerStatus" + k, api_.getIntegerStatus(i.c, kind, &is), e);
      break;
    case 3:
      check(&i, "fmi2GetBooleanStatus" + k, api_.getBooleanStatus(i.c, kind, &is), e);
      break;
    default:
      check(&i, "fmi2GetStringStatus" + k, api_.getStringStatus(i.c, kind, &ss), e);
  }
}

void Sequence::misc(Inst& i) {
  switch (pick(5)) {
    case 0: {
      static const fmi2String cats[] = {"logEvents", "logStatusError", "logAll"};
      const bool nullCats = chance(0.3), on = chance(0.7);
      const int s = check(&i,
                          std::string("fmi2SetDebugLogging(") + (on ? "on" : "off") +
                              (nullCats ? ", 2, NULL)" : ", logEvents logStatusError logAll)"),
                          api_.setDebugLogging(i.c, on ? fmi2True : fmi2False, nullCats ? 2 : 3,
                                               nullCats ? nullptr : cats),
                          inState(i, allowed::kAny, nullCats ? Expect::Error : Expect::Any));
      if (s <= kWarning && !nullCats) i.errorsLogged = on;
      break;
    }
    case 1: {
      unsigned vr = 0;
      double dv = 1.0, out = 0.0;
      check(&i, "fmi2GetDirectionalDerivative",
            api_.getDirectionalDerivative(i.c, &vr, 1, &vr, 1, &dv, &out),
            inState(i, allowed::kGet, Expect::Any));
      break;
    }
    case 2:
      check(&i, "fmi2CancelStep", api_.cancelStep(i.c),
            inState(i, allowed::kCancelStep, Expect::Any));
      break;
    case 3: {  // a NULL array with n > 0
      check(&i, "fmi2GetReal(NULL vr, n 2)", api_.getReal(i.c, nullptr, 2, nullptr), Expect::Error);
      break;
    }
    default: {
      fmi2String out = nullptr;
      unsigned vr = 0;
      check(
          &i, "fmi2GetString(vr 0)", api_.getString(i.c, &vr, 1, &out),
          inState(i, allowed::kGet,
                  md_.variables.empty() || md_.variables[0].type != VarType::String ? Expect::Error
                                                                                    : Expect::Any));
    }
  }
}

void Sequence::nullInstance() {
  double x = 0;
  unsigned vr = 0;
  check(nullptr, "fmi2DoStep(NULL instance)", api_.doStep(nullptr, 0.0, 1e-3, fmi2True),
        Expect::Error);
  check(nullptr, "fmi2GetReal(NULL instance)", api_.getReal(nullptr, &vr, 1, &x), Expect::Error);
}

void Sequence::cleanUp() {
  // Free every state through an instance of this FMU (one made for it if none is left), then
  // every instance: LeakSanitizer checks at exit that nothing is left.
  if (!saved_.empty() && insts_.empty()) {
    fmi2Component c = api_.instantiate("cleanup", 1, md_.guid.c_str(), location_.c_str(),
                                       &callbacks_, fmi2False, fmi2False);
    if (!c) fail("fmi2Instantiate for the clean-up returned NULL");
    if (c) insts_.push_back(Inst{c, "cleanup", Record{}});
  }
  for (Saved& s : saved_) {
    if (insts_.empty()) break;
    const int st = api_.freeFMUstate(insts_.front().c, &s.s);
    if (st > kWarning)
      fail("fmi2FreeFMUstate at the clean-up returned " + std::string(statusName(st)));
  }
  saved_.clear();
  for (Inst& i : insts_) api_.freeInstance(i.c);
  insts_.clear();
}

void printTrace(const std::vector<std::string>& trace) {
  for (std::size_t k = 0; k < trace.size(); ++k)
    std::fprintf(stderr, "  %4zu  %s\n", k + 1, trace[k].c_str());
}

std::uint64_t g_seed = 0;

[[maybe_unused]] void onSanitizerReport() {
  if (!Sequence::current) return;
  std::fprintf(
      stderr, "fmi_fuzz: sanitizer report in the sequence of seed %" PRIu64 "; its calls so far:\n",
      g_seed);
  printTrace(Sequence::current->trace());
}

std::string g_lastMessage;  ///< the last message of the life cycles' logger
void recordingLogger(void*, fmi2String, int, fmi2String, fmi2String message, ...) {
  g_lastMessage = message ? message : "";
}

/// N plain life cycles of legal calls only (instantiate, initialize, 3 steps, get every Real, FMU
/// state get/serialize/deserialize/set/free, reset, initialize and step again, terminate, free):
/// every call must return fmi2OK and every value read be finite. Run before the random sequences
/// (an FMU that refused every legal call with a tidy fmi2Error would pass those), and alone with
/// --cycles N for a memory checker such as valgrind. Returns 0, or 1 naming the first failure.
int lifeCycles(FmiApi& api, const ModelDescription& md, const std::string& dir, long n) {
  CallbackFunctions cb{};
  cb.logger = &recordingLogger;
  cb.allocateMemory = std::calloc;
  cb.freeMemory = std::free;
  const std::string location = "file://" + dir + "/resources";
  std::vector<VR> reals;
  for (const auto& v : md.variables)
    if (v.type == VarType::Real) reals.push_back(v.vr);
  std::vector<double> values(reals.size());
  std::string failure;
  auto ok = [&failure](const char* call, int s) {
    if (s != kOK && failure.empty())
      failure = std::string(call) + " returned " + statusName(s) + " (" + g_lastMessage + ")";
  };
  auto initializeAndStep = [&](fmi2Component c) {
    ok("fmi2SetupExperiment", api.setupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    ok("fmi2EnterInitializationMode", api.enterInitializationMode(c));
    ok("fmi2ExitInitializationMode", api.exitInitializationMode(c));
    for (int i = 0; i < 3; ++i) ok("fmi2DoStep", api.doStep(c, i * 1e-3, 1e-3, fmi2True));
    ok("fmi2GetReal", api.getReal(c, reals.data(), reals.size(), values.data()));
    for (std::size_t k = 0; k < values.size() && failure.empty(); ++k)
      if (!std::isfinite(values[k]))
        failure =
            "fmi2GetReal: value reference " + std::to_string(reals[k]) + " is " + num(values[k]);
  };
  for (long k = 0; k < n && failure.empty(); ++k) {
    g_lastMessage.clear();
    fmi2Component c =
        api.instantiate("cycle", 1, md.guid.c_str(), location.c_str(), &cb, fmi2False, fmi2False);
    if (!c) {
      failure = "fmi2Instantiate returned NULL (" + g_lastMessage + ")";
      break;
    }
    initializeAndStep(c);
    fmi2FMUstate s = nullptr, t = nullptr;
    std::size_t size = 0;
    ok("fmi2GetFMUstate", api.getFMUstate(c, &s));
    ok("fmi2SerializedFMUstateSize", api.serializedFMUstateSize(c, s, &size));
    std::vector<char> bytes(size);
    ok("fmi2SerializeFMUstate", api.serializeFMUstate(c, s, bytes.data(), size));
    ok("fmi2DeSerializeFMUstate", api.deSerializeFMUstate(c, bytes.data(), size, &t));
    ok("fmi2SetFMUstate", api.setFMUstate(c, t));
    ok("fmi2FreeFMUstate", api.freeFMUstate(c, &s));
    ok("fmi2FreeFMUstate", api.freeFMUstate(c, &t));
    ok("fmi2Reset", api.reset(c));
    initializeAndStep(c);
    ok("fmi2Terminate", api.terminate(c));
    api.freeInstance(c);
  }
  if (!failure.empty()) {
    std::fprintf(stderr, "fmi_fuzz %s: FAILED: a legal life cycle: %s\n",
                 md.modelIdentifier.c_str(), failure.c_str());
    return 1;
  }
  std::printf("fmi_fuzz %s: %ld legal life cycles, every call fmi2OK\n", md.modelIdentifier.c_str(),
              n);
  return 0;
}

int run(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: fmi_fuzz <unzipped FMU dir> [--sequences N] [--seed S] [--calls L] "
                 "[--trace] [--cycles N]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const char* env = std::getenv("FREEFLOAT_FUZZ_SEQUENCES");
  long sequences = env ? std::atol(env) : 200;
  std::uint64_t seed = 1;
  int calls = 120;
  bool trace = false;
  long cycles = 0;
  for (int a = 2; a < argc; ++a) {
    const std::string arg = argv[a];
    const bool more = a + 1 < argc;
    if (arg == "--sequences" && more)
      sequences = std::atol(argv[++a]);
    else if (arg == "--seed" && more)
      seed = std::strtoull(argv[++a], nullptr, 10);
    else if (arg == "--calls" && more)
      calls = std::atoi(argv[++a]);
    else if (arg == "--trace")
      trace = true;
    else if (arg == "--cycles" && more)
      cycles = std::atol(argv[++a]);
    else {
      std::fprintf(stderr, "fmi_fuzz: unknown argument '%s'\n", arg.c_str());
      return 2;
    }
  }
  const ModelDescription md = readModelDescription(dir);
  FmiApi api(dir + "/binaries/linux64/" + md.modelIdentifier + ".so");
  if (cycles > 0) return lifeCycles(api, md, dir, cycles);
  if (lifeCycles(api, md, dir, 1) != 0) return 1;
  loadResource(dir);
  struct Cleanup {
    ~Cleanup() { removeScratch(); }
  } cleanup;
#if defined(__SANITIZE_ADDRESS__)
  __sanitizer_set_death_callback(&onSanitizerReport);
#endif
  Stats stats;
  Sequence::stream = trace;
  for (long k = 0; k < sequences; ++k) {
    g_seed = seed + static_cast<std::uint64_t>(k);
    Sequence seq(api, md, dir, g_seed, calls, stats);
    Sequence::current = &seq;
    const bool ok = seq.run();
    Sequence::current = nullptr;
    ++stats.sequences;
    if (!ok && !trace) {
      std::fprintf(stderr, "fmi_fuzz %s: seed %" PRIu64 " (%s):\n", md.modelIdentifier.c_str(),
                   g_seed, seq.failure().c_str());
      printTrace(seq.trace());
    }
    if (!ok) {
      std::fprintf(stderr,
                   "fmi_fuzz %s: FAILED at seed %" PRIu64
                   ": %s\n  replay: fmi_fuzz %s "
                   "--seed %" PRIu64 " --sequences 1 --calls %d --trace\n",
                   md.modelIdentifier.c_str(), g_seed, seq.failure().c_str(), dir.c_str(), g_seed,
                   calls);
      return 1;
    }
  }
  // The sequences step as often as a master would: a random but legal doStep succeeds unless
  // a random value set before it makes it fail (refusing all of them is a broken FMU).
  if (sequences >= 20 && stats.okSteps == 0) {
    std::fprintf(stderr, "fmi_fuzz %s: FAILED: no fmi2DoStep succeeded in %ld sequences\n",
                 md.modelIdentifier.c_str(), sequences);
    return 1;
  }
  std::printf("fmi_fuzz %s: %ld sequences (seeds %" PRIu64 "..%" PRIu64
              "), %ld calls, "
              "0 wrong statuses; %ld calls that must be refused were; doStep: %ld succeeded "
              "(%.1f per sequence), %ld failed; statuses OK %ld, Warning %ld, Discard %ld, "
              "Error %ld\n",
              md.modelIdentifier.c_str(), stats.sequences, seed,
              seed + static_cast<std::uint64_t>(sequences) - 1, stats.calls, stats.mustError,
              stats.okSteps, sequences ? double(stats.okSteps) / double(sequences) : 0.0,
              stats.failedSteps, stats.statuses[0], stats.statuses[1], stats.statuses[2],
              stats.statuses[3]);
  return 0;
}

}  // namespace
}  // namespace ff::fuzz

int main(int argc, char** argv) {
  try {
    return ff::fuzz::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fmi_fuzz: %s\n", e.what());
    return 2;
  }
}
