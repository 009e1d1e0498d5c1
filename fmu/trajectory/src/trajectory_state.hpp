// The trajectory FMU's State (DESIGN §5, §7): every parameter, output and derived value of an
// instance, shared by its variable table and its model.
#pragma once

namespace ff::traj {

enum Shape { kTable4 = 1, kMinJerk = 2, kCircle = 3 };

struct TrajectoryState {
  // parameters
  int shape = kTable4;
  double t_start = 0.0;
  double A = 0.0, n = 0.0, T = 1.0;
  double u[3] = {}, p0[3] = {}, quat0[4] = {};
  double goal_r[3] = {}, goal_quat[4] = {}, duration = 1.0;
  double circle_radius = 0.0, circle_normal[3] = {}, circle_dir[3] = {};
  double circle_turns = 1.0, circle_duration = 1.0;
  // outputs
  double ref_r[3] = {}, ref_quat[4] = {}, ref_twist[6] = {}, ref_acc[6] = {};
  // derived at initialization (kept here so that a restored FMU state is complete)
  double time = 0.0;
  double q0n[4] = {}, q1n[4] = {}, un[3] = {}, e1[3] = {}, e3[3] = {};
};

}  // namespace ff::traj
