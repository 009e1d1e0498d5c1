// The adaptation FMU's State (DESIGN §5, §6), and the declarations its table, checks and model
// share.
#pragma once

#include <freefloat/fmi/model.hpp>

namespace ff::adapt {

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
  double hold = 1.0;  ///< 1: the target is held, learn; 0: ahat stays (0 or 1, Real)
  // output and continuous state
  double ahat[10] = {};
  double x[10] = {};
  // law 3: L[nu], L[W(nu, 0)] (column-major 6 x 10), L[f]
  double nu_f[6] = {}, wq_f[60] = {}, f_f[6] = {};
};
/// The variable table (adaptation_description.cpp).
ff::fmi::ModelDescription describeAdaptation();

/// The parameter checks at initialization (adaptation_checks.cpp); throws ff::fmi::Error naming
/// the parameter.
void validateParameters(const AdaptationState& s);

}  // namespace ff::adapt
