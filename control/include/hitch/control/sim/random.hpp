#pragma once
/// \file
/// Seeded pseudo-random numbers for the plant simulator, bit-identical on every platform with
/// IEEE-754 doubles: xoshiro256** (Blackman & Vigna) seeded through splitmix64, uniforms from the
/// top 53 bits, normals by the Box-Muller transform written out here (std::normal_distribution
/// is implementation-defined). Transcendental functions come from the C library (std::log,
/// std::sqrt, std::cos, std::sin); glibc's are correctly rounded for these in practice.

#include <array>
#include <cstdint>

namespace hitch::control {

/// xoshiro256** generator with uniform and standard-normal draws. Cheap to copy; no allocation.
class Random {
 public:
  /// Seeds the four 64-bit state words with successive splitmix64 outputs of `seed`, so that
  /// any seed (including 0) gives a valid, well-mixed state.
  explicit Random(std::uint64_t seed) noexcept;

  /// Next raw 64-bit output of xoshiro256**.
  std::uint64_t next_u64() noexcept;

  /// Uniform on [0, 1): the top 53 bits of next_u64() times 2^-53.
  double uniform() noexcept;

  /// Standard normal N(0, 1) by Box-Muller: each pair of uniforms gives two normals; the second
  /// is returned by the next call.
  double normal() noexcept;

 private:
  std::array<std::uint64_t, 4> s_{};
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

}  // namespace hitch::control
