// Parameter validation of the trajectory FMU: every failure is an ff::fmi::Error naming the
// parameter; recoverable oddities (a non-unit quaternion or direction) are normalized with a
// logged warning.
#pragma once

#include <freefloat/fmi/model.hpp>

namespace ff::traj {

/// Every Real parameter of the model description must be finite (read through its offset).
void requireFiniteParameters(const ff::fmi::ModelDescription& md, const void* state);
void requirePositive(const char* name, double value);
/// out = in / |in|; Error if |in| is (nearly) zero, warning if |in| is not 1.
void normalizedQuaternion(ff::fmi::Context& ctx, const char* name, const double in[4],
                          double out[4]);
void normalizedDirection(ff::fmi::Context& ctx, const char* name, const double in[3],
                         double out[3]);
/// e3 = normal / |normal|, e1 = the part of dir orthogonal to e3, normalized. Error if either is
/// zero or if dir is (nearly) parallel to the normal.
void circlePlane(ff::fmi::Context& ctx, const double normal[3], const double dir[3], double e3[3],
                 double e1[3]);

}  // namespace ff::traj
