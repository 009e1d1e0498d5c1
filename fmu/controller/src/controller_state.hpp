// State, port table and input handling shared by both controller FMUs (DESIGN §5).
//
// controller.fmu and controller_gj.fmu declare their variables with the one function below, so
// their port sets (names, causalities, variabilities, units, start values) are identical by
// construction and an SSP swaps one for the other by its source alone.
#pragma once

#include <freefloat/dynamics/api.hpp>
#include <freefloat/fmi/model.hpp>
#include <freefloat/robot_fmi/robot_parameters.hpp>
#include <string>
#include <vector>

#include "task_error.hpp"

namespace ff::ctrl {

/// Capacity of the joint arrays; the instance's count is robot.nj (its table's robot.joints).
constexpr int kMaxJoints = ff::dyn::kMaxJoints;

struct ControllerState {
  // ---- parameters (DESIGN §6 defaults: the chapter's gains)
  double Kv[6];
  double Lambda[6];
  double kNull = 0.0;
  double pinvDamping = 0.0;
  double condMax = 0.0;
  /// The joint-space task of the joints off the ee's chain (DESIGN §18), in the null space of
  /// the ee task: qdd_0 = -Kq (q - q0) - Dq qd there, -k_null qd on the chain.
  double Kq = 0.0;
  double Dq = 0.0;
  double q0[kMaxJoints];
  ff::dyn::RobotParams robot;
  ff::fmi::Ee2Params ee2;  ///< a second end-effector (DESIGN §18), joint 0 = none
  double Kv2[6];           ///< its task: a_2 = deta_2 + Kv2 s_2, eta_2 with the error gain Kp2
  double Kp2[6];
  // ---- inputs
  double q[kMaxJoints];
  double qd[kMaxJoints];
  double eeR[3];
  double eeQuat[4];
  double eeTwist[6];
  double refR[3];
  double refQuat[4];
  double refTwist[6];
  double refAcc[6];
  double ahat[10];
  double ee2R[3], ee2Quat[4], ee2Twist[6];  ///< the second end-effector (robot.ee2.joint)
  double ref2R[3], ref2Quat[4], ref2Twist[6], ref2Acc[6];  ///< and its reference
  // ---- outputs
  double qddCmd[kMaxJoints];
  double s[6];
  double eta[6];
  double deta[6];
  double eP[3];
  double eO[3];
  double cond = 0.0;
  // ---- log bookkeeping: warn on entering a condition, inform on leaving it, not every step
  int damped = 0;          ///< the last pseudo-inverse was damped
  int eeQuatOffUnit = 0;   ///< the last ee.quat input was not unit
  int refQuatOffUnit = 0;  ///< the last ref.quat input was not unit
  int ee2QuatOffUnit = 0;
  int ref2QuatOffUnit = 0;
};

/// The common variable table for an arm of `joints` joints (controller_description.cpp).
/// `condOf` names the matrix whose condition number is output `cond`; `condInputs` are the
/// inputs cond depends on (q for H_em; q and ahat for J*).
ff::fmi::ModelDescription describeController(int joints, const std::string& modelName,
                                             const std::string& description,
                                             const std::string& condOf,
                                             const std::vector<std::string>& condInputs);
/// The tables of controller.fmu (controller_description.cpp) and controller_gj.fmu
/// (controller_gj_description.cpp).
ff::fmi::ModelDescription describePassivityController(int joints);
ff::fmi::ModelDescription describeGeneralizedJacobianController(int joints);

/// Checks the parameters at initialization (controller_checks.cpp, as the two below); throws
/// ff::fmi::Error naming the parameter.
void validateParameters(const ControllerState& s);

/// Checks the tunable gains Kv, Lambda, Kq and Dq (at every evaluation: they may change between
/// steps).
void validateGains(const ControllerState& s);

/// Reads the task inputs of State: normalizes a non-unit quaternion (a warning on entering that
/// condition), rejects a zero or non-finite one with an Error naming the variable.
TaskInputs readTaskInputs(ControllerState& s, ff::fmi::Context& ctx);

/// The second end-effector's task inputs (ee2.*, ref2.*), as readTaskInputs.
TaskInputs readTask2Inputs(ControllerState& s, ff::fmi::Context& ctx);

/// Writes e_p, e_o, eta, deta, s into State.
void writeTaskOutputs(ControllerState& s, const TaskReference& r);

/// Logs entering / leaving the damped pseudo-inverse (once per transition) and stores cond.
void reportConditioning(ControllerState& s, ff::fmi::Context& ctx, const char* matrixName,
                        double cond, bool damped, double lambda);

/// Throws ff::fmi::Error naming the first non-finite output (after doStep: "doStep only checks").
void checkOutputsFinite(const ControllerState& s, double t);

}  // namespace ff::ctrl
