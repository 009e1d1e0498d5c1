// No heap allocation in the hot path. Counted while the algorithms run on a Data built
// beforehand: every global operator new, and every call of the malloc family, because Eigen
// allocates its dynamic matrices with malloc, not with operator new. glibc lets a program
// replace malloc; these forward to glibc's own allocator. Its own test binary, because it
// replaces the global allocation functions.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "helpers.hpp"

namespace {
std::atomic<long> g_news{0}, g_mallocs{0};
}

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  ++g_mallocs;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  ++g_mallocs;
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  ++g_mallocs;
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  ++g_mallocs;
  return __libc_memalign(a, n);
}
void* memalign(std::size_t a, std::size_t n) {
  ++g_mallocs;
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  ++g_mallocs;
  *p = __libc_memalign(a, n);
  return *p ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t n) {
  ++g_news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_news;
  if (void* p = __libc_memalign(static_cast<std::size_t>(a), n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace ff::dyn;
using namespace ff::dyn::test;

TEST(NoAlloc, CountersSeeOperatorNewAndEigen) {
  const long news = g_news, mallocs = g_mallocs;
  auto* x = new VecX(100);  // the object by operator new, its 100 doubles by Eigen's malloc
  delete x;
  EXPECT_GE(g_news - news, 1);
  EXPECT_GE(g_mallocs - mallocs, 2);
  // and inside the library: building a Data allocates its Eigen matrices
  const Model m = defaultModel(true);
  const long before = g_mallocs;
  {
    const Data d(m);
  }
  EXPECT_GE(g_mallocs - before, 10);
}

TEST(NoAlloc, HotPathDoesNotAllocate) {
  const Model m = defaultModel(true);
  Data d(m);
  std::mt19937 rng(60);
  const State st = randomState(m, rng);
  const VecX tau = VecX::Random(m.nv), qdd = VecX::Random(m.nj), vdot = VecX::Random(m.nv);
  const Vec6 nu = Vec6::Random(), eta = Vec6::Random(), deta = Vec6::Random();
  const Vec10 pi = TargetParams().pi();
  double sink = 0;
  const long news = g_news, mallocs = g_mallocs;
  for (int rep = 0; rep < 3; ++rep) {
    forwardKinematics(m, d, st.pb, st.Qb, st.q);
    computeVelocities(m, d, st.v);
    crba(m, d);
    coriolisMatrix(m, d, st.v);
    nonLinearEffects(m, d, st.v);
    rnea(m, d, st.v, vdot);
    computeJacobian(m, d);
    computeJacobianTimeVariation(m, d, st.v);
    sink += eeAcceleration(m, d, vdot)[0];
    forwardDynamics(m, d, st.v, tau);
    baseAccelerationFromJoints(m, d, st.v, qdd);
    invertedChain(m, d);
    invertedChainTaskRows(m, d);
    sink += baseTwistFromEe(m, d, nu, st.q)[0];
    sink += momentum(m, d, st.v)[0] + kineticEnergy(m, d, st.v);
    sink += regressorY(nu, eta, deta)(0, 0) + regressorW(nu, deta)(0, 0);
    sink += inertiaCoriolis(nu, pi)(0, 0) + spatialInertia(pi)(0, 0);
  }
  EXPECT_EQ(g_news - news, 0);
  EXPECT_EQ(g_mallocs - mallocs, 0);
  EXPECT_TRUE(std::isfinite(sink));
}
