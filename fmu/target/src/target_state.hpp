// The target FMU's State (DESIGN §17): every parameter, input, output and state of an instance
// in one plain struct, so that FMU state get/set/serialize is a copy.
#pragma once

namespace ff::target {

struct TargetState {
  // ---- parameters (world of DESIGN §2; inertia about the CoM in body axes, DESIGN §2 order)
  double mass = 0.0;
  double com[3] = {};
  double inertia[6] = {};
  double handleXyz[3] = {}, handleRpy[3] = {};
  double r0[3] = {}, quat0[4] = {}, v0[3] = {}, w0[3] = {};
  double rtol = 0.0;
  // ---- inputs (from the plant)
  double attached = 0.0;  ///< > 0.5: attached (Real in type, as the plant's captured)
  double heldR[3] = {}, heldQuat[4] = {}, heldTwist[6] = {};
  // ---- state: CoM position and velocity, attitude (world <- body), angular momentum about
  // the CoM (world axes). Torque-free: vc and L are constant while the target flies free.
  double c[3] = {}, vc[3] = {}, Q[4] = {}, L[3] = {};
  int initialized = 0;
  int heldQuatOffUnit = 0;  ///< held.quat was off unit at the last read (one warning)
  int steps = 0;            ///< cumulative explicit Runge-Kutta steps (solver.steps)
  // ---- outputs
  double targetR[3] = {}, targetQuat[4] = {}, targetTwist[6] = {};
  double handleR[3] = {}, handleQuat[4] = {}, handleTwist[6] = {};
  double momentum[6] = {};
  double kineticEnergy = 0.0;
};

}  // namespace ff::target
