// Gaussian noise of the sensor FMU whose whole state is four 64-bit words, so that it
// lives in the plain FMU State and a restored run draws the very same numbers.
// xoshiro256** (Blackman & Vigna) seeded through splitmix64; normals by Box-Muller.
#pragma once

#include <cmath>
#include <cstdint>

namespace ff::sensor {

/// Plain data: copied with the FMU State.
struct RngState {
  std::uint64_t s[4];
};

/// splitmix64 spreads a small seed over the 256-bit state (the seeding recommended by the
/// xoshiro authors; an all-zero state, which xoshiro cannot leave, is then impossible).
inline RngState seedRng(std::uint64_t seed) {
  RngState r{};
  for (auto& word : r.s) {
    seed += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = seed;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    word = z ^ (z >> 31);
  }
  return r;
}

inline std::uint64_t nextU64(RngState& r) {
  const auto rotl = [](std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); };
  const std::uint64_t result = rotl(r.s[1] * 5, 7) * 9;
  const std::uint64_t t = r.s[1] << 17;
  r.s[2] ^= r.s[0];
  r.s[3] ^= r.s[1];
  r.s[1] ^= r.s[2];
  r.s[0] ^= r.s[3];
  r.s[2] ^= t;
  r.s[3] = rotl(r.s[3], 45);
  return result;
}

/// Uniform in (0, 1]: the top 53 bits, shifted by one ulp so that log() below never sees 0.
inline double nextUniform(RngState& r) {
  return (static_cast<double>(nextU64(r) >> 11) + 1.0) * 0x1.0p-53;
}

/// Two independent standard normals (Box-Muller); both are used, so no spare is kept.
inline void nextNormalPair(RngState& r, double& a, double& b) {
  const double radius = std::sqrt(-2.0 * std::log(nextUniform(r)));
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double angle = kTwoPi * nextUniform(r);
  a = radius * std::cos(angle);
  b = radius * std::sin(angle);
}

}  // namespace ff::sensor
