// The plant FMU model: State handling, CVODE stepping and the outputs (DESIGN §4).
#pragma once

#include <freefloat/fmi/model.hpp>
#include <functional>
#include <memory>
#include <optional>

#include "cvode_integrator.hpp"
#include "erk_integrator.hpp"
#include "plant_dynamics.hpp"
#include "plant_state.hpp"

namespace ff::plant {

/// The plant's variable table for an arm of `joints` joints.
ff::fmi::ModelDescription describePlant(int joints);
/// The continuous states of its Model Exchange form (plant_me.cpp), into md.
void declareContinuousStates(ff::fmi::ModelDescription& md, int joints);

/// Derived data (dynamics workspace, CVODE memory) is rebuilt from the State whenever the
/// State changes wholesale, so that a restored state continues bit-identically.
class PlantModel : public ff::fmi::ModelT<PlantState>, private OdeSystem {
 public:
  void onReset(ff::fmi::Context&) override;
  void exitInitialization(ff::fmi::Context&) override;
  void doStep(ff::fmi::Context&, double t, double h) override;
  void updateOutputs(ff::fmi::Context&) override;
  void onStateRestored(ff::fmi::Context&) override;
  // Model Exchange (plant_me.cpp, DESIGN §19).
  void getContinuousStates(double* x) const override;
  void setContinuousStates(ff::fmi::Context&, const double* x) override;
  void derivatives(ff::fmi::Context&, double t, double* dx) override;
  void completedIntegratorStep(ff::fmi::Context&) override;

  /// The CVODE method of the torque and servo modes (see README, "Integration").
  static CvodeIntegrator::Method methodFor(int actuation);
  /// The integrator of a mode (README, "Integration"): ARKODE's fixed-step ERK with one step of
  /// kErkTable per communication step in acceleration mode, CVODE at rtol/atol otherwise.
  static std::unique_ptr<Integrator> defaultIntegrator(const PlantState& s);
  static constexpr const char* kErkTable = "ARKODE_ZONNEVELD_5_3_4";  ///< 5 stages, order 4

  /// Replaces defaultIntegrator from the next initialization or restore on: the method study
  /// of bench/plant_methods.cpp runs the same model with other integrators.
  using IntegratorFactory = std::function<std::unique_ptr<Integrator>(const PlantState&)>;
  void setIntegratorFactory(IntegratorFactory factory) { factory_ = std::move(factory); }

 private:
  void rhs(double t, const double* x, double* xdot) override;
  bool hasJacobian() const override { return s.actuation == kServo; }
  void jacobian(double t, const double* x, double* dfdx) override;
  /// Validates the parameters, builds the dynamics and (unless initialized) the initial state.
  void prepare();
  void buildSolver();
  void writeOutputs();
  /// DESIGN §17, at the start of a step: the grasp test and, inside tolerance, the weld
  /// (plant_capture.cpp).
  void tryCapture(ff::fmi::Context& ctx, double t);
  void writeHeld();
  /// The model of the parameters: in capture mode the hand is empty until the capture, then
  /// holds payloadPi.
  ff::dyn::Model buildPlantModel() const;
  void checkOutputsFinite() const;

  bool initialized() const { return s.nx > 0; }

  /// The second end-effector's kinematics (robot.ee2.joint != 0): its own model and data.
  void writeEe2();

  std::unique_ptr<PlantDynamics> dynamics_;
  std::optional<ff::dyn::Model> ee2Model_;
  std::optional<ff::dyn::Data> ee2Data_;
  std::unique_ptr<Integrator> solver_;
  IntegratorFactory factory_;
  PlantInputs stepInputs_;  // the inputs frozen for the step being integrated
  double tStart_ = 0.0;     // the step's start time and full state (closed-form joints)
  double xStart_[ix::kMaxSize] = {};
  double x_[ix::kMaxSize] = {}, xdot_[ix::kMaxSize] = {};  // scratch of rhs()
};

}  // namespace ff::plant
