// Target FMU (DESIGN §17): the target spacecraft as one torque-free rigid body with a handle.
// Free, it integrates its own motion over each step (rigid_body.hpp); attached, its outputs
// are those of the handle pose and twist the plant holds (inputs held.*), and a step stores
// that motion, so that a target let go would fly on from where it was last held.
#include <freefloat/fmi/checks.hpp>
#include <freefloat/fmi/registration.hpp>
#include <memory>
#include <stdexcept>
#include <string>

#include "rigid_body.hpp"
#include "target_checks.hpp"
#include "target_description.hpp"

namespace ff::target {

class TargetModel : public ff::fmi::ModelT<TargetState> {
 public:
  void exitInitialization(ff::fmi::Context& ctx) override;
  void doStep(ff::fmi::Context& ctx, double t, double h) override;
  void updateOutputs(ff::fmi::Context& ctx) override;
  void onStateRestored(ff::fmi::Context&) override {
    if (s.initialized) prepare();
  }

 private:
  void prepare();
  Motion stored() const;
  void store(const Motion& m);
  Motion current(ff::fmi::Context& ctx);

  Body body_;
  std::unique_ptr<ExplicitRk> rk_;
};

void TargetModel::prepare() {
  body_ = bodyOf(s);
  if (!rk_) rk_ = std::make_unique<ExplicitRk>(kErkTable);
}

Motion TargetModel::stored() const {
  Motion m;
  m.c = Vec3(s.c[0], s.c[1], s.c[2]);
  m.vc = Vec3(s.vc[0], s.vc[1], s.vc[2]);
  m.Q = Quat(s.Q[0], s.Q[1], s.Q[2], s.Q[3]);
  m.L = Vec3(s.L[0], s.L[1], s.L[2]);
  return m;
}

void TargetModel::store(const Motion& m) {
  for (int i = 0; i < 3; ++i) {
    s.c[i] = m.c[i];
    s.vc[i] = m.vc[i];
    s.L[i] = m.L[i];
  }
  s.Q[0] = m.Q.w();
  s.Q[1] = m.Q.x();
  s.Q[2] = m.Q.y();
  s.Q[3] = m.Q.z();
}

void TargetModel::exitInitialization(ff::fmi::Context& ctx) {
  s.initialized = 0;
  prepare();
  store(initialMotion(ctx, body_, s));
  s.steps = 0;
  s.initialized = 1;
}

Motion TargetModel::current(ff::fmi::Context& ctx) {
  if (s.attached > 0.5) return fromHandleFrame(body_, heldHandle(ctx, s, &s.heldQuatOffUnit));
  return stored();
}

void TargetModel::doStep(ff::fmi::Context& ctx, double t, double h) {
  if (!s.initialized) throw ff::fmi::Error("target: doStep before exitInitializationMode");
  Motion m = current(ctx);
  if (s.attached > 0.5) {  // held: the plant's motion, nothing to integrate
    store(m);
    return;
  }
  try {
    s.steps += static_cast<int>(advance(body_, m, h, s.rtol, *rk_));
  } catch (const std::runtime_error& e) {
    throw ff::fmi::Error("target: the step from t = " + ff::fmi::formatNumber(t, 6) +
                         " could not be integrated (|L| = " + ff::fmi::formatNumber(m.L.norm(), 6) +
                         " kg.m2/s): " + e.what());
  }
  store(m);
}

void TargetModel::updateOutputs(ff::fmi::Context& ctx) {
  if (!s.initialized) exitInitialization(ctx);
  const Motion m = current(ctx);
  const auto write = [](const FrameMotion& f, double* r, double* q, double* twist) {
    for (int i = 0; i < 3; ++i) {
      r[i] = f.r[i];
      twist[i] = f.v[i];
      twist[3 + i] = f.w[i];
    }
    // q and -q are one attitude: the sign with w >= 0, as the plant's base.quat.
    const Quat u = f.q.w() < 0.0 ? Quat(-f.q.coeffs()) : f.q;
    q[0] = u.w();
    q[1] = u.x();
    q[2] = u.y();
    q[3] = u.z();
  };
  write(bodyFrame(body_, m), s.targetR, s.targetQuat, s.targetTwist);
  write(handleFrame(body_, m), s.handleR, s.handleQuat, s.handleTwist);
  const Vec6 h = momentum(body_, m);
  for (int i = 0; i < 6; ++i) s.momentum[i] = h[i];
  s.kineticEnergy = kineticEnergy(body_, m);
}

}  // namespace ff::target

FF_FMI_REGISTER_MODEL(ff::target::TargetModel, ff::target::targetTable)
