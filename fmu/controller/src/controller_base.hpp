// Life cycle shared by both controller FMUs: no continuous state, every output a function of the
// current inputs and parameters, recomputed in updateOutputs (direct feedthrough).
#pragma once

#include <freefloat/dynamics/api.hpp>
#include <freefloat/fmi/model.hpp>

#include <optional>
#include <stdexcept>
#include <string>

#include "controller_state.hpp"

namespace ff::ctrl {

class ControllerBase : public ff::fmi::ModelT<ControllerState> {
 public:
  void onReset(ff::fmi::Context&) override { ready_ = false; }
  void enterInitialization(ff::fmi::Context&, double) override { initializing_ = true; }
  void exitInitialization(ff::fmi::Context&) override {
    prepare();
    initializing_ = false;
  }
  /// Nothing to integrate: the step only checks that the outputs held over it are finite.
  void doStep(ff::fmi::Context&, double t, double h) override { checkOutputsFinite(s, t + h); }
  void updateOutputs(ff::fmi::Context& ctx) override {
    // Parameters may still change during initialization mode: rebuild on every evaluation there.
    if (initializing_ || !ready_) prepare();
    compute(ctx);
  }
  void onStateRestored(ff::fmi::Context&) override { prepare(); }

 protected:
  /// The control law: reads the inputs of s, writes every output of s.
  virtual void compute(ff::fmi::Context& ctx) = 0;

  std::optional<ff::dyn::Model> model_;  ///< robot only; derived from s.robot
  std::optional<ff::dyn::Data> data_;

 private:
  void prepare() {
    validateParameters(s);
    try {
      model_ = ff::dyn::buildModel(s.robot);
    } catch (const std::invalid_argument& e) {
      throw ff::fmi::Error(std::string("robot parameters: ") + e.what());
    }
    data_.emplace(*model_);
    ready_ = true;
  }

  bool ready_ = false;
  bool initializing_ = false;
};

}  // namespace ff::ctrl
