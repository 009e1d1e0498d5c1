// Adaptation FMU: the estimate ahat of the target's inertia parameters pi (DESIGN §3, §5, §6).
// ahat is a continuous state, advanced exactly over each communication step with the inputs
// held (laws.hpp); the output is the state, so it has no direct feedthrough.
#include <freefloat/fmi/checks.hpp>
#include <freefloat/fmi/registration.hpp>
#include <string>

#include "adaptation_state.hpp"
#include "laws.hpp"

namespace {

using ff::adapt::AdaptationState;
using ff::adapt::describeAdaptation;
using ff::adapt::kComposite;
using ff::adapt::kCompositeFiltered;
using ff::adapt::kGradient;
using ff::adapt::kNone;

std::string str(double v) { return ff::fmi::formatNumber(v); }

class AdaptationModel : public ff::fmi::ModelT<AdaptationState> {
 public:
  void exitInitialization(ff::fmi::Context& ctx) override;
  void doStep(ff::fmi::Context& ctx, double t, double h) override;
  void updateOutputs(ff::fmi::Context&) override {
    for (int i = 0; i < 10; ++i) s.ahat[i] = s.x[i];
  }

 private:
  ff::adapt::Filtered filter() const;
  void storeFilter(const ff::adapt::Filtered& f);
  bool project(ff::fmi::Context& ctx, const std::string& when);
  ff::adapt::Signals signals() const;
};

bool AdaptationModel::project(ff::fmi::Context& ctx, const std::string& when) {
  Eigen::Map<ff::adapt::Vec10> x(s.x);
  bool changed = false;
  x = ff::adapt::projectConsistent(x, &changed);
  if (changed) ctx.info("ahat projected onto physically consistent values " + when);
  return changed;
}

ff::adapt::Filtered AdaptationModel::filter() const {
  return {Eigen::Map<const ff::adapt::Vec6>(s.nu_f), Eigen::Map<const ff::dyn::Mat6x10>(s.wq_f),
          Eigen::Map<const ff::adapt::Vec6>(s.f_f)};
}

void AdaptationModel::storeFilter(const ff::adapt::Filtered& f) {
  Eigen::Map<ff::adapt::Vec6>(s.nu_f) = f.nu;
  Eigen::Map<ff::dyn::Mat6x10>(s.wq_f) = f.wq;
  Eigen::Map<ff::adapt::Vec6>(s.f_f) = f.f;
}

void AdaptationModel::exitInitialization(ff::fmi::Context& ctx) {
  ff::adapt::validateParameters(s);
  for (int i = 0; i < 10; ++i) s.x[i] = s.ahat0[i];
  storeFilter(ff::adapt::settledFilter(signals()));  // law 3's filter starts in steady state
  if (s.projection && project(ctx, "at initialization"))
    ctx.warning(
        "parameter 'ahat0' is not physically consistent; the initial ahat is its "
        "projection");
}

ff::adapt::Signals AdaptationModel::signals() const {
  using V = Eigen::Map<const ff::adapt::Vec6>;
  return {V(s.ee_twist), V(s.ee_acc), V(s.eta), V(s.deta), V(s.s), V(s.ft_wrench)};
}

void AdaptationModel::doStep(ff::fmi::Context& ctx, double t, double h) {
  if (s.law == kNone) return;  // ahat = ahat0, untouched
  Eigen::Map<ff::adapt::Vec10> x(s.x);
  const Eigen::Map<const ff::adapt::Vec10> gammaInv(s.gamma_inv);
  const ff::adapt::Signals in = signals();
  const Eigen::Map<const ff::adapt::Vec6> R(s.R);
  ff::adapt::Vec10 next;
  if (s.law == kGradient) {
    next = ff::adapt::gradientStep(x, gammaInv, in, h);
  } else if (s.law == kComposite) {
    next = ff::adapt::compositeStep(x, gammaInv, R, in, h);
  } else {
    constexpr double kTwoPi = 6.283185307179586476925286766559;
    ff::adapt::Filtered f = filter();
    next = ff::adapt::compositeFilteredStep(x, gammaInv, R, kTwoPi * s.filter_cutoff, in, f, h);
    if (next.allFinite()) storeFilter(f);  // the filter runs on while the estimate is held
  }
  if (!(s.hold > 0.5)) return;  // no target held: nothing to learn, ahat stays
  if (!next.allFinite())
    throw ff::fmi::Error("ahat is no longer finite after the step from t = " + str(t) +
                         " (h = " + str(h) + "); inputs or gains too large");
  x = next;
  if (s.projection) project(ctx, "after the step from t = " + str(t));
}

}  // namespace

FF_FMI_REGISTER_MODEL(AdaptationModel, describeAdaptation)
