#include "task_error.hpp"

namespace ff::ctrl {

OrientationError orientationError(const Quat& Q, const Quat& QdIn, const Vec3& omega,
                                  const Vec3& omegaD) {
  const double xi = Q.w();
  const Vec3 eps = Q.vec();
  Quat Qd = QdIn;
  // Q_d and -Q_d are the same attitude; take the one nearer to Q so that e_o measures the
  // shortest rotation and the feedback never unwinds a full turn.
  if (Qd.w() * xi + Qd.vec().dot(eps) < 0.0) Qd.coeffs() = -Qd.coeffs();
  const double xiD = Qd.w();
  const Vec3 epsD = Qd.vec();

  OrientationError out;
  // Chapter §3.1: e_o = xi eps_d - xi_d eps - eps_d x eps, the vector part of Q_err = Q_d Q^*.
  out.eo = xi * epsD - xiD * eps - epsD.cross(eps);
  out.xi = xiD * xi + epsD.dot(eps);
  // With Qdot = 1/2 (0, omega) Q (world omega):
  //   Q_err' = 1/2 (0, omega_d) Q_err - 1/2 Q_err (0, omega),
  // whose vector part is 1/2 xi_err (omega_d - omega) + 1/2 (omega_d + omega) x e_o.
  out.deo = 0.5 * out.xi * (omegaD - omega) + 0.5 * (omegaD + omega).cross(out.eo);
  return out;
}

TaskReference taskReference(const TaskInputs& in, const Vec6& Kv) {
  const Mat3 R = in.Q.toRotationMatrix();
  const Vec3 pdot = R * in.nu.head<3>();   // world linear velocity of the ee origin
  const Vec3 omega = R * in.nu.tail<3>();  // world angular velocity
  const Vec3 omegaB = in.nu.tail<3>();
  const Vec3 pdotD = in.refTwist.head<3>();
  const Vec3 omegaD = in.refTwist.tail<3>();

  TaskReference r;
  r.ep = in.pd - in.p;
  r.dep = pdotD - pdot;
  const OrientationError oe = orientationError(in.Q, in.Qd, omega, omegaD);
  r.eo = oe.eo;
  r.deo = oe.deo;

  // World reference velocity w_r = xdot_d + Kv x~ and its derivative (chapter §3.1).
  const Vec3 wrLin = pdotD + Kv.head<3>().cwiseProduct(r.ep);
  const Vec3 wrAng = omegaD + Kv.tail<3>().cwiseProduct(r.eo);
  const Vec3 dwrLin = in.refAcc.head<3>() + Kv.head<3>().cwiseProduct(r.dep);
  const Vec3 dwrAng = in.refAcc.tail<3>() + Kv.tail<3>().cwiseProduct(r.deo);

  // Body components: eta = R^T w_r; d/dt(R^T w) = R^T wdot - omega_b x (R^T w), since
  // Rdot = R [omega_b]x.
  r.eta.head<3>() = R.transpose() * wrLin;
  r.eta.tail<3>() = R.transpose() * wrAng;
  r.deta.head<3>() = R.transpose() * dwrLin - omegaB.cross(r.eta.head<3>());
  r.deta.tail<3>() = R.transpose() * dwrAng - omegaB.cross(r.eta.tail<3>());
  r.s = r.eta - in.nu;  // eq. (8)
  return r;
}

}  // namespace ff::ctrl
