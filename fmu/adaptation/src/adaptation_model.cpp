// Adaptation FMU: the estimate ahat of the target's inertia parameters pi (DESIGN §3, §5, §6).
// ahat is a continuous state, advanced exactly over each communication step with the inputs
// held (laws.hpp); the output is the state, so it has no direct feedthrough.
#include <array>
#include <cmath>
#include <freefloat/fmi/checks.hpp>
#include <freefloat/fmi/model.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>
#include <string>

#include "laws.hpp"

namespace {

using ff::fmi::Causality;
using ff::fmi::linearAngular;
using ff::fmi::piUnits;
using ff::fmi::Variability;

enum Law { kNone = 0, kGradient = 1, kComposite = 2, kCompositeFiltered = 3 };

struct AdaptationState {
  // parameters
  int law = kGradient;
  int projection = 0;
  double gamma_inv[10] = {}, R[6] = {}, ahat0[10] = {};
  double filter_cutoff = 0.0;
  // inputs (end-effector body coordinates)
  double ee_twist[6] = {}, ee_acc[6] = {}, eta[6] = {}, deta[6] = {}, s[6] = {};
  double ft_wrench[6] = {};
  // output and continuous state
  double ahat[10] = {};
  double x[10] = {};
  // law 3: L[nu], L[W(nu, 0)] (column-major 6 x 10), L[f]
  double nu_f[6] = {}, wq_f[60] = {}, f_f[6] = {};
};
using S = AdaptationState;

// Chapter §6 gains in the pi order (m, h, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz).
constexpr std::array<double, 10> kGammaInv{5e3, 10, 10, 10, 5e2, 5e2, 5e2, 5e-4, 5e-4, 5e-4};

void declareInputs(ff::fmi::Declarer<S>& d) {
  const auto twist = linearAngular("m/s", "rad/s");
  const auto acc = linearAngular("m/s2", "rad/s2");
  d.real("ee.twist", &S::ee_twist).input().units(twist).description("ee body twist nu");
  d.real("ee.acc", &S::ee_acc).input().units(acc).description("ee body acceleration a_e");
  d.real("eta", &S::eta).input().units(twist).description("Reference twist eta, body");
  d.real("deta", &S::deta).input().units(acc).description("Derivative of eta, body");
  d.real("s", &S::s).input().units(twist).description("Reference error s = eta - nu, body");
  d.real("ft.wrench", &S::ft_wrench)
      .input()
      .units(linearAngular("N", "N.m"))
      .description("Wrist F/T wrench, ee axes");
}

ff::fmi::ModelDescription describeAdaptation() {
  ff::fmi::ModelDescription md;
  md.modelName = "adaptation";
  md.description =
      "FreeFloat target-parameter adaptation: none, gradient (eq. 23), composite "
      "(eq. 25), composite on filtered signals";
  md.defaultExperiment = {0.0, 20.0, 1e-3, 0.0};
  ff::fmi::Declarer<S> d(md);
  const auto P = Causality::Parameter;
  const auto F = Variability::Fixed;
  d.integer("law", &S::law, P, F,
            "Update law: 0 none, 1 gradient (eq. 23), 2 composite (eq. 25), 3 composite on "
            "filtered signals (no acceleration)",
            kGradient);
  // Gamma^-1 mixes units per entry (kg.s2/m2 for the mass, ...): declared dimensionless.
  d.real("gamma_inv", &S::gamma_inv, P, F, "", "Adaptation gain Gamma^-1 (diagonal, pi order)",
         kGammaInv);
  // R weights force (N) and torque (N.m) errors alike, as the chapter's R = 0.5 1 does.
  d.real("R", &S::R, P, F, "", "Composite law weight R (diagonal)",
         std::array<double, 6>{0.5, 0.5, 0.5, 0.5, 0.5, 0.5});
  d.real("filter.cutoff", &S::filter_cutoff, P, F, "Hz",
         "Law 3: cutoff of the first-order filter of the prediction error", 5.0);
  d.real("ahat0", &S::ahat0).parameter().units(piUnits()).description("Initial estimate of pi");
  d.boolean("projection", &S::projection, P, F,
            "Project ahat onto physically consistent parameters after each step", false);
  declareInputs(d);
  d.real("ahat", &S::ahat)
      .output()
      .units(piUnits())
      .description(
          "Estimate of pi = (m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the ee "
          "origin, ee axes");
  return md;  // ahat is a state: no feedthrough declared
}

std::string str(double v) { return ff::fmi::formatNumber(v); }

std::string item(const char* name, int i) {
  return std::string(name) + "[" + std::to_string(i + 1) + "]";
}

class AdaptationModel : public ff::fmi::ModelT<AdaptationState> {
 public:
  void exitInitialization(ff::fmi::Context& ctx) override;
  void doStep(ff::fmi::Context& ctx, double t, double h) override;
  void updateOutputs(ff::fmi::Context&) override {
    for (int i = 0; i < 10; ++i) s.ahat[i] = s.x[i];
  }

 private:
  void validate() const;
  ff::adapt::Filtered filter() const;
  void storeFilter(const ff::adapt::Filtered& f);
  bool project(ff::fmi::Context& ctx, const std::string& when);
  ff::adapt::Signals signals() const;
};

void AdaptationModel::validate() const {
  if (s.law < kNone || s.law > kCompositeFiltered)
    throw ff::fmi::Error("parameter 'law' = " + std::to_string(s.law) +
                         " is not one of 0 (none), 1 (gradient), 2 (composite), 3 "
                         "(composite_filtered)");
  if (s.law == kCompositeFiltered && !(s.filter_cutoff > 0.0 && std::isfinite(s.filter_cutoff)))
    throw ff::fmi::Error("parameter 'filter.cutoff' must be finite and > 0 for law 3, got " +
                         str(s.filter_cutoff) + " Hz");
  for (int i = 0; i < 10; ++i) {
    // Zero freezes that parameter; a negative gain would make V = a~^T Gamma a~ indefinite.
    if (!(s.gamma_inv[i] >= 0.0) || !std::isfinite(s.gamma_inv[i]))
      throw ff::fmi::Error("parameter '" + item("gamma_inv", i) +
                           "' must be finite and >= 0, got " + str(s.gamma_inv[i]));
    if (!std::isfinite(s.ahat0[i]))
      throw ff::fmi::Error("parameter '" + item("ahat0", i) + "' is not finite (" +
                           str(s.ahat0[i]) + ")");
  }
  for (int i = 0; i < 6; ++i)
    if (!(s.R[i] > 0.0) || !std::isfinite(s.R[i]))
      throw ff::fmi::Error("parameter '" + item("R", i) + "' must be finite and > 0, got " +
                           str(s.R[i]));
}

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
  validate();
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
    if (next.allFinite()) storeFilter(f);
  }
  if (!next.allFinite())
    throw ff::fmi::Error("ahat is no longer finite after the step from t = " + str(t) +
                         " (h = " + str(h) + "); inputs or gains too large");
  x = next;
  if (s.projection) project(ctx, "after the step from t = " + str(t));
}

}  // namespace

FF_FMI_REGISTER_MODEL(AdaptationModel, describeAdaptation)
