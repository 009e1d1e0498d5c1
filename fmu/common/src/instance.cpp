#include "instance.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "freefloat/fmi/checks.hpp"
#include "freefloat/fmi/registration.hpp"
#include "me_table.hpp"
#include "table.hpp"

namespace ff::fmi {

const char* stateName(unsigned s) {
  switch (s) {
    case kInstantiated:
      return "Instantiated";
    case kInitializationMode:
      return "InitializationMode";
    case kStepComplete:
      return "StepComplete";
    case kStepInProgress:
      return "StepInProgress";
    case kStepFailed:
      return "StepFailed";
    case kStepCanceled:
      return "StepCanceled";
    case kTerminated:
      return "Terminated";
    case kError:
      return "Error";
    case kFatal:
      return "Fatal";
    case kEventMode:
      return "EventMode";
    case kContinuousTimeMode:
      return "ContinuousTimeMode";
  }
  return "unknown";
}

Instance::Instance(std::string name, std::unique_ptr<LogSink> sink, bool loggingOn,
                   ModelDescription md, std::string guid)
    : md_(std::move(md)),
      firstState_(firstStateReference(md_)),
      meX_(md_.modelExchange ? md_.continuousStates.size() : 0),
      meDx_(meX_.size()),
      guid_(std::move(guid)),
      name_(std::move(name)),
      sink_(std::move(sink)),
      function_("fmi2Instantiate") {
  // Errors are status reports, not debug output: on unless switched off explicitly.
  enabled_.fill(loggingOn);
  enabled_[static_cast<int>(Category::Error)] = true;
  enabled_[static_cast<int>(Category::Fatal)] = true;
  reset();
}

std::string escapeFormat(const std::string& message) {
  std::string escaped;
  escaped.reserve(message.size());
  for (char ch : message) {
    escaped += ch;
    if (ch == '%') escaped += '%';
  }
  return escaped;
}

void Instance::log(fmi2Status status, Category category, const std::string& message) const {
  if (!sink_ || !enabled_[static_cast<int>(category)]) return;
  sink_->write(name_, status, categoryName(category), message);
}

void Instance::warning(const std::string& message) {
  if (callStatus_ < fmi2Warning) callStatus_ = fmi2Warning;
  log(fmi2Warning, Category::Warning, where() + ": " + message);
}

void Instance::info(const std::string& message) {
  log(fmi2OK, Category::Events, where() + ": " + message);
}

void Instance::setDebugLogging(bool on, std::size_t n, const fmi2String categories[]) {
  if (n == 0) {
    enabled_.fill(on);
    return;
  }
  if (!categories) throw Error("categories[] is NULL but nCategories = " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!categories[i]) throw Error("categories[" + std::to_string(i) + "] is NULL");
    const std::string c = categories[i];
    bool known = c == "logAll";
    if (known) enabled_.fill(on);
    for (int k = 0; k < static_cast<int>(Category::Count); ++k) {
      if (c == categoryName(static_cast<Category>(k))) {
        enabled_[k] = on;
        known = true;
      }
    }
    if (!known)
      throw Error("unknown log category '" + c +
                  "' (known: logEvents, logStatusWarning, "
                  "logStatusDiscard, logStatusError, logStatusFatal, logAll)");
  }
}

fmi2Status Instance::beginCall(const char* function) {
  function_ = function;
  callStatus_ = fmi2OK;
  return callStatus_;
}

std::string Instance::where() const {
  return std::string(function_) + " (instance '" + name_ + "', t = " + formatNumber(bk.time) + ")";
}

void Instance::reset() {
  // A new model object (fresh derived caches) with the State's own defaults, then the declared
  // start values on top: the table is the one source of truth for what a variable starts at.
  model_ = createModel();
  if (!model_) throw Error("createModel() returned no model");
  for (const auto& v : md_.variables) {
    if (!v.hasStart) continue;
    if (v.type == Type::Real)
      std::memcpy(stateBytes() + v.offset, &v.start, sizeof(double));
    else
      writeInt(v, static_cast<int>(v.start));
  }
  bk = Bookkeeping{};
  model_->onReset(*this);
}

void Instance::setupExperiment(bool toleranceDefined, double tolerance, double startTime,
                               bool stopTimeDefined, double stopTime) {
  if (!std::isfinite(startTime)) throw Error("startTime is not finite");
  if (stopTimeDefined && !(stopTime >= startTime))
    throw Error("stopTime " + formatNumber(stopTime) + " is before startTime " +
                formatNumber(startTime));
  if (toleranceDefined && !(tolerance > 0)) throw Error("tolerance must be > 0");
  bk.toleranceDefined = toleranceDefined;
  bk.tolerance = tolerance;
  bk.startTime = startTime;
  bk.stopTimeDefined = stopTimeDefined;
  bk.stopTime = stopTime;
  bk.time = startTime;
  bk.lastSuccessfulTime = startTime;
}

void Instance::enterInitialization() {
  model_->enterInitialization(*this, bk.startTime);
  bk.fmiState = kInitializationMode;
  bk.dirty = 1;
}

void Instance::exitInitialization() {
  model_->exitInitialization(*this);
  bk.fmiState = kStepComplete;
  bk.dirty = 1;
}

void Instance::doStep(double t, double h) {
  if (!std::isfinite(h) || !(h > 0))
    throw Error("communicationStepSize must be a finite number > 0, got " + formatNumber(h));
  // The master's clock t0 + k*h and ours (t_k-1 + h) differ by rounding only: allow that,
  // relative to the step, plus a few ulps of the time itself.
  const double eps = std::numeric_limits<double>::epsilon();
  const double tol = 1e-6 * h + 16 * eps * std::max(std::fabs(t), std::fabs(bk.time));
  if (!std::isfinite(t) || std::fabs(t - bk.time) > tol)
    throw Error("currentCommunicationPoint " + formatNumber(t) + " is not the instance time " +
                formatNumber(bk.time) + " (tolerance " + formatNumber(tol) +
                "); steps must follow each other (restore an FMU state to go back)");
  if (bk.stopTimeDefined && t + h > bk.stopTime + tol)
    throw Error("step to " + formatNumber(t + h) + " goes past stopTime " +
                formatNumber(bk.stopTime));
  try {
    model_->doStep(*this, t, h);
  } catch (const Discard& d) {
    bk.fmiState = kStepFailed;
    bk.lastSuccessfulTime = d.lastSuccessfulTime;
    bk.dirty = 1;
    throw;
  }
  bk.time = t + h;  // the master's communication point is the reference, not a running sum
  bk.lastSuccessfulTime = bk.time;
  bk.dirty = 1;
}

const Variable& Instance::variable(fmi2ValueReference vr, Type expected) const {
  if (vr >= md_.variables.size())
    throw Error("value reference " + std::to_string(vr) + " does not exist (model '" +
                md_.modelName + "' has " + std::to_string(md_.variables.size()) + " variables)");
  const Variable& v = md_.variables[vr];
  const bool ok = v.type == expected || (expected == Type::Integer && v.type == Type::Enumeration);
  if (!ok)
    throw Error("variable '" + v.name + "' (vr " + std::to_string(vr) + ") is a " +
                toString(v.type) + ", not accessible with " + function_);
  return v;
}

void Instance::refreshOutputs() {
  if (!bk.dirty || bk.fmiState == kError) return;
  // In Initialization Mode the outputs are those of the initial state that the current
  // parameters and inputs give: exitInitialization computes it (it may run repeatedly).
  if (bk.fmiState == kInitializationMode) model_->exitInitialization(*this);
  model_->updateOutputs(*this);
  bk.dirty = 0;
}

void Instance::writeInt(const Variable& v, int x) {
  std::memcpy(stateBytes() + v.offset, &x, sizeof(int));
}

int Instance::readInt(const Variable& v) const {
  int x;
  std::memcpy(&x, stateBytes() + v.offset, sizeof(int));
  return x;
}

void Instance::getReal(const fmi2ValueReference vr[], std::size_t n, fmi2Real value[]) {
  for (std::size_t i = 0; i < n; ++i) variable(vr[i], Type::Real);
  refreshOutputs();
  for (std::size_t i = 0; i < n; ++i) {
    const Variable& v = md_.variables[vr[i]];
    if (v.causality == Causality::Independent)
      value[i] = bk.time;
    else if (vr[i] >= firstState_)
      value[i] = continuousValue(vr[i]);
    else
      std::memcpy(&value[i], stateBytes() + v.offset, sizeof(double));
  }
  // No importer may receive a NaN or an infinity with fmi2OK or fmi2Warning: whatever the
  // model computed from inputs that were finite but absurd (qd = -1e308), it is an error here,
  // at the get that would hand it out, naming the variable.
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(value[i])) {
      const Variable& v = md_.variables[vr[i]];
      throw Error(std::string(toString(v.causality)) + " '" + v.name + "' (vr " +
                  std::to_string(vr[i]) + ") is " +
                  (std::isnan(value[i]) ? "nan" : formatNumber(value[i])) +
                  ", not a finite number");
    }
}

void Instance::getInteger(const fmi2ValueReference vr[], std::size_t n, fmi2Integer value[]) {
  for (std::size_t i = 0; i < n; ++i) variable(vr[i], Type::Integer);
  refreshOutputs();
  for (std::size_t i = 0; i < n; ++i) value[i] = readInt(md_.variables[vr[i]]);
}

void Instance::getBoolean(const fmi2ValueReference vr[], std::size_t n, fmi2Boolean value[]) {
  for (std::size_t i = 0; i < n; ++i) variable(vr[i], Type::Boolean);
  refreshOutputs();
  for (std::size_t i = 0; i < n; ++i)
    value[i] = readInt(md_.variables[vr[i]]) ? fmi2True : fmi2False;
}

// FMI 2.0 section 4.2.4: what may be set in which state. On the hot path (inputs while
// stepping) no string is built; the message is made only when the set is refused.
void Instance::checkSettable(const Variable& v) const {
  const char* refusal = nullptr;
  const bool input = v.causality == Causality::Input;
  if (v.variability == Variability::Constant || v.causality == Causality::Independent ||
      !requiresStart(v)) {
    refusal = " cannot be set: it is computed by the model";
  } else if (bk.fmiState == kInstantiated) {
    return;  // initial exact/approx, or an input's start
  } else if (bk.fmiState == kInitializationMode) {
    if (input || effectiveInitial(v) == Initial::Exact) return;
    refusal = " has initial approx: set it before fmi2EnterInitializationMode";
  } else if (bk.fmiState == kStepComplete || bk.fmiState == kEventMode) {
    if (input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable))
      return;
    refusal = " can only be set before fmi2ExitInitializationMode";
  } else if (bk.fmiState == kContinuousTimeMode) {
    if (input) return;
    refusal = " can only be set in event mode";
  } else {
    refusal = " cannot be set in this state";
  }
  throw Error("variable '" + v.name + "' (vr " + std::to_string(v.valueReference) + ", " +
              toString(v.causality) + ", " + toString(v.variability) + ")" + refusal + " (state " +
              stateName(bk.fmiState) + ")");
}

void Instance::setReal(const fmi2ValueReference vr[], std::size_t n, const fmi2Real value[]) {
  // Check everything first, so that a rejected call changes nothing.
  for (std::size_t i = 0; i < n; ++i) {
    const Variable& v = variable(vr[i], Type::Real);
    checkSettable(v);
    if (!std::isfinite(value[i]))
      throw Error("value " + formatNumber(value[i]) + " for variable '" + v.name +
                  "' is not a finite number");
  }
  for (std::size_t i = 0; i < n; ++i)
    std::memcpy(stateBytes() + md_.variables[vr[i]].offset, &value[i], sizeof(double));
  if (n > 0) bk.dirty = 1;
}

void Instance::setInteger(const fmi2ValueReference vr[], std::size_t n, const fmi2Integer value[]) {
  for (std::size_t i = 0; i < n; ++i) {
    const Variable& v = variable(vr[i], Type::Integer);
    checkSettable(v);
    if (v.type != Type::Enumeration) continue;
    const EnumType* type = nullptr;
    for (const auto& e : md_.enumTypes)
      if (e.name == v.enumType) type = &e;
    if (value[i] < 1 || static_cast<std::size_t>(value[i]) > type->items.size())
      throw Error("value " + std::to_string(value[i]) + " for variable '" + v.name +
                  "' is not an item of enumeration '" + v.enumType + "' (1.." +
                  std::to_string(type->items.size()) + ")");
  }
  for (std::size_t i = 0; i < n; ++i) writeInt(md_.variables[vr[i]], value[i]);
  if (n > 0) bk.dirty = 1;
}

void Instance::setBoolean(const fmi2ValueReference vr[], std::size_t n, const fmi2Boolean value[]) {
  for (std::size_t i = 0; i < n; ++i) checkSettable(variable(vr[i], Type::Boolean));
  for (std::size_t i = 0; i < n; ++i) writeInt(md_.variables[vr[i]], value[i] ? 1 : 0);
  if (n > 0) bk.dirty = 1;
}

// ------------------------------------------------------------------------- Model Exchange
void Instance::checkStateCount(std::size_t n, const char* what) const {
  if (!md_.modelExchange) throw Error("not supported: Model Exchange (co-simulation only)");
  if (n != md_.continuousStates.size())
    throw Error(std::string(what) + ": nx is " + std::to_string(n) + ", model '" + md_.modelName +
                "' has " + std::to_string(md_.continuousStates.size()) + " continuous states");
}

void Instance::getContinuousStates(fmi2Real x[], std::size_t n) {
  checkStateCount(n, "states");
  refreshOutputs();  // in Initialization Mode: the initial state of the current parameters
  model_->getContinuousStates(x);
}

void Instance::setContinuousStates(const fmi2Real x[], std::size_t n) {
  checkStateCount(n, "states");
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i]))
      throw Error("state " + md_.continuousStates[i].name + " = " + formatNumber(x[i]) +
                  " is not a finite number");
  model_->setContinuousStates(*this, x);
  bk.dirty = 1;
}

void Instance::getDerivatives(fmi2Real dx[], std::size_t n) {
  checkStateCount(n, "derivatives");
  refreshOutputs();  // in Initialization Mode: the initial state of the current parameters
  model_->derivatives(*this, bk.time, dx);
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(dx[i]))
      throw Error("derivative of " + md_.continuousStates[i].name + " is not finite");
}

void Instance::getNominals(fmi2Real x[], std::size_t n) const {
  checkStateCount(n, "nominals");
  for (std::size_t i = 0; i < n; ++i) x[i] = md_.continuousStates[i].nominal;
}

void Instance::setTime(double t) {
  if (!std::isfinite(t)) throw Error("time " + formatNumber(t) + " is not finite");
  if (!md_.modelExchange) throw Error("not supported: Model Exchange (co-simulation only)");
  bk.time = t;
  bk.dirty = 1;
}

void Instance::completedIntegratorStep() {
  model_->completedIntegratorStep(*this);
  bk.lastSuccessfulTime = bk.time;
  bk.dirty = 1;
}

double Instance::continuousValue(fmi2ValueReference vr) {
  const std::size_t m = meX_.size(), k = vr - firstState_;
  if (k < m) {
    model_->getContinuousStates(meX_.data());
    return meX_[k];
  }
  model_->derivatives(*this, bk.time, meDx_.data());
  return meDx_[k - m];
}

}  // namespace ff::fmi
