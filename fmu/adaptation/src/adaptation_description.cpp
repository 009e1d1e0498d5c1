// The adaptation FMU's variable table (DESIGN §5, §6): modelDescription.xml is generated from
// it.
#include <array>
#include <freefloat/fmi/declarer.hpp>
#include <freefloat/robot_fmi/vector_units.hpp>

#include "adaptation_state.hpp"

namespace ff::adapt {
namespace {

using ff::fmi::linearAngular;
using ff::fmi::piUnits;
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
  // DESIGN §17: the capture starts with an empty hand; the Capture variants connect the plant's
  // captured here, so that nothing is learnt of a target that is not held. Real 0/1 as the
  // capture's flags are; 1 by default (Table 4 holds the target from t = 0).
  d.real("hold", &S::hold)
      .input()
      .variability(ff::fmi::Variability::Discrete)
      .description("The target is held (1: learn; 0: ahat stays where it is; 0 or 1, Real)")
      .start(1.0);
}

}  // namespace

ff::fmi::ModelDescription describeAdaptation() {
  ff::fmi::ModelDescription md;
  md.modelName = "adaptation";
  md.description =
      "FreeFloat target-parameter adaptation: none, gradient (eq. 23), composite "
      "(eq. 25), composite on filtered signals";
  md.defaultExperiment = ff::fmi::kTable4Experiment;
  ff::fmi::Declarer<S> d(md);
  d.integer("law", &S::law)
      .parameter()
      .description(
          "Update law: 0 none, 1 gradient (eq. 23), 2 composite (eq. 25), 3 composite on "
          "filtered signals (no acceleration)")
      .start(kGradient);
  // Gamma^-1 mixes units per entry (kg.s2/m2 for the mass, ...): declared dimensionless.
  d.real("gamma_inv", &S::gamma_inv)
      .parameter()
      .description("Adaptation gain Gamma^-1 (diagonal, pi order)")
      .start(kGammaInv);
  // R weights force (N) and torque (N.m) errors alike, as the chapter's R = 0.5 1 does.
  d.real("R", &S::R)
      .parameter()
      .description("Composite law weight R (diagonal)")
      .start(std::array<double, 6>{0.5, 0.5, 0.5, 0.5, 0.5, 0.5});
  d.real("filter.cutoff", &S::filter_cutoff)
      .parameter()
      .unit("Hz")
      .description("Law 3: cutoff of the first-order filter of the prediction error")
      .start(5.0);
  d.real("ahat0", &S::ahat0).parameter().units(piUnits()).description("Initial estimate of pi");
  d.boolean("projection", &S::projection)
      .parameter()
      .description("Project ahat onto physically consistent parameters after each step")
      .start(0.0);
  declareInputs(d);
  d.real("ahat", &S::ahat)
      .output()
      .units(piUnits())
      .description(
          "Estimate of pi = (m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the ee "
          "origin, ee axes");
  return md;  // ahat is a state: no feedthrough declared
}

}  // namespace ff::adapt
