// No heap allocation per step in the controller and adaptation models: after initialization,
// the work of a master's step (outputs from new inputs, then doStep) is counted by
// alloc_counter.hpp. The models are the FMUs' own classes, hosted without the FMI layer
// (fmi/hosted.hpp); the layer's value copies are not what is measured here.
#include <gtest/gtest.h>

#include <cmath>
#include <freefloat/dynamics/api.hpp>
#include <freefloat/fmi/hosted.hpp>
#include <string>

#include "../alloc_counter.hpp"

FF_FMI_HOSTED(controller)
FF_FMI_HOSTED(controller_gj)
FF_FMI_HOSTED(adaptation)

namespace {

using ff::fmi::Hosted;
namespace reg = ff::fmi::registry;

void fill(Hosted& m, const char* name, double base) {
  int n = 0;
  double* v = m.real(name, &n);
  for (int i = 0; i < n; ++i) v[i] = base + 0.1 * i;
}

/// Steps `model` `steps` times with inputs changed before each step; returns the allocations
/// (operator new + malloc family) counted over all of them.
template <class Change>
long allocationsOfSteps(Hosted& m, int steps, Change change) {
  m.model().enterInitialization(m, 0.0);
  m.model().exitInitialization(m);
  m.model().updateOutputs(m);  // the first evaluation may log (and so allocate) once
  const long before = g_news + g_mallocs;
  for (int k = 0; k < steps; ++k) {
    change(k);
    m.model().updateOutputs(m);
    m.model().doStep(m, 1e-3 * k, 1e-3);
  }
  return g_news + g_mallocs - before;
}

TEST(ModelsNoAlloc, CountersSeeAnAllocation) {
  const long before = g_news + g_mallocs;
  auto* x = new Eigen::VectorXd(100);
  delete x;
  EXPECT_GE(g_news + g_mallocs - before, 2);
}

/// Both controllers: the evaluation of the law (kinematics, dynamics, pseudo-inverse) and the
/// step, at a regular pose (the exact pseudo-inverse) and at the singular stretched-out q = 0
/// (the damped one, after its warning was logged once).
void expectControllerDoesNotAllocate(Hosted& c, bool singular) {
  int n = 0;
  double* q = c.real("q", &n);
  const auto q0 = ff::dyn::defaultQ0();
  for (int i = 0; i < n; ++i) q[i] = singular ? 0.0 : q0[i];
  fill(c, "qd", 0.01);
  fill(c, "ee.twist", 0.02);
  fill(c, "ahat", 1.0);
  fill(c, "ref.acc", 0.001);
  double* refR = c.real("ref.r", nullptr);
  const long allocs = allocationsOfSteps(c, 20, [&](int k) {
    q[1] = (singular ? 0.0 : q0[1]) + 1e-3 * k;
    refR[0] = 1e-3 * k;
  });
  EXPECT_EQ(allocs, 0);
  double* qdd = c.real("qdd_cmd", nullptr);
  EXPECT_TRUE(std::isfinite(qdd[0]) && qdd[0] != 0.0);  // it did compute
  // cond_max = 500: the pose chosen is (or is not) past it, so both pseudo-inverses are covered
  EXPECT_EQ(*c.real("cond", nullptr) > 500.0, singular);
}

class ControllerNoAlloc : public ::testing::TestWithParam<bool> {};

TEST_P(ControllerNoAlloc, PassivityEvaluationDoesNotAllocate) {
  Hosted c("controller", reg::controller::description(), reg::controller::create());
  expectControllerDoesNotAllocate(c, GetParam());
}

TEST_P(ControllerNoAlloc, GeneralizedJacobianEvaluationDoesNotAllocate) {
  Hosted c("controller_gj", reg::controller_gj::description(), reg::controller_gj::create());
  expectControllerDoesNotAllocate(c, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Poses, ControllerNoAlloc, ::testing::Values(false, true),
                         [](const auto& info) {
                           return std::string(info.param ? "singular" : "regular");
                         });

class AdaptationNoAlloc : public ::testing::TestWithParam<int> {};

TEST_P(AdaptationNoAlloc, StepDoesNotAllocate) {
  Hosted a("adaptation", reg::adaptation::description(), reg::adaptation::create());
  a.setInteger("law", GetParam());
  fill(a, "ee.twist", 0.01);
  fill(a, "ee.acc", 0.02);
  fill(a, "eta", 0.03);
  fill(a, "deta", 0.04);
  fill(a, "ft.wrench", 1.0);
  double* s = a.real("s", nullptr);
  const long allocs = allocationsOfSteps(a, 20, [&](int k) { s[0] = 1e-3 * (k + 1); });
  EXPECT_EQ(allocs, 0);
  EXPECT_NE(a.real("ahat", nullptr)[0], 0.0);  // it did adapt
}

std::string lawName(const ::testing::TestParamInfo<int>& info) {
  const char* names[] = {"none", "gradient", "composite", "composite_filtered"};
  return names[info.param];
}

INSTANTIATE_TEST_SUITE_P(Laws, AdaptationNoAlloc, ::testing::Values(1, 2, 3), lawName);

}  // namespace
