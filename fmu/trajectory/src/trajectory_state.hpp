// The trajectory FMU's State (DESIGN §5, §7): every parameter, output and derived value of an
// instance, shared by its variable table and its model.
#pragma once

namespace ff::traj {

enum Shape { kTable4 = 1, kMinJerk = 2, kCircle = 3, kApproach = 4 };
/// What the approach does after the capture (DESIGN §17).
enum After { kHold = 1, kAfterTable4 = 2 };

struct TrajectoryState {
  // parameters
  int shape = kTable4;
  double t_start = 0.0;
  double A = 0.0, n = 0.0, T = 1.0;
  double u[3] = {}, p0[3] = {}, quat0[4] = {};
  double goal_r[3] = {}, goal_quat[4] = {}, duration = 1.0;
  double circle_radius = 0.0, circle_normal[3] = {}, circle_dir[3] = {};
  double circle_turns = 1.0, circle_duration = 1.0;
  double approach_gain = 0.0, approach_v_max = 0.0, approach_w_max = 0.0, approach_ramp = 1.0;
  double approach_tol_r = 0.0, approach_tol_angle = 0.0;
  int approach_detumble = 1;  ///< after the capture, bring the held target to rest first
  double approach_brake_acc = 0.0, approach_brake_alpha = 0.0;
  int after = kHold;
  // inputs (approach): the handle, and the plant's captured (0 or 1)
  double handle_r[3] = {}, handle_quat[4] = {}, handle_twist[6] = {};
  double captured = 0.0;
  // inputs (approach, detumble): the end-effector's pose and body twist, read at the capture
  double ee_r[3] = {}, ee_quat[4] = {}, ee_twist[6] = {};
  // outputs
  double grasp = 0.0;  ///< approach: 1 once the reference is on the handle (0 or 1, Real)
  double ref_r[3] = {}, ref_quat[4] = {}, ref_twist[6] = {}, ref_acc[6] = {};
  // derived at initialization (kept here so that a restored FMU state is complete)
  double time = 0.0;
  double lastTime = 0.0;  ///< start of the last step (approach: the handle's rate over it)
  double q0n[4] = {}, q1n[4] = {}, un[3] = {}, e1[3] = {}, e3[3] = {};
  // approach: the reference pose reached, the last handle twist and the handle's rates over
  // the last step (held until the next step), whether the grasp was raised, and the capture
  // (latched at the first step with captured = 1: pose, twist (world) and the detumble's
  // duration)
  double pd[3] = {}, qd[4] = {}, lastTwist[6] = {}, handleRate[6] = {};
  int haveLastTwist = 0, raised = 0, latched = 0;
  double tCapture = 0.0, pc[3] = {}, qc[4] = {}, twistC[6] = {}, tBrake = 0.0;
};

}  // namespace ff::traj
