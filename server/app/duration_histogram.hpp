#pragma once
/// \file
/// A fixed-size histogram of durations (or any positive quantity) with logarithmic bins, for
/// quantiles over a service that runs for days without growing: 2 % wide bins from 1 us to
/// 100 s (about 930 bins), plus an underflow (<= 1 us) and an overflow bin. Quantiles are exact
/// to the bin (reported as the bin's upper edge, i.e. never optimistic), min and max are exact.
/// Not thread-safe: one owner (the telemetry consumer).

#include <array>
#include <cmath>
#include <cstdint>

namespace hitch::app {

class DurationHistogram {
 public:
  static constexpr double kMinS = 1e-6;
  static constexpr double kMaxS = 100.0;
  static constexpr double kGrowth = 1.02;
  /// Bins between kMinS and kMaxS: ceil(ln(kMaxS / kMinS) / ln(kGrowth)).
  static constexpr int kBins = 931;

  void add(double value_s) noexcept {
    if (!std::isfinite(value_s)) return;
    ++counts_[static_cast<std::size_t>(bin_of(value_s))];
    ++count_;
    sum_s_ += value_s;
    if (count_ == 1 || value_s < min_s_) min_s_ = value_s;
    if (count_ == 1 || value_s > max_s_) max_s_ = value_s;
  }
  void clear() noexcept { *this = DurationHistogram{}; }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] double sum_s() const noexcept { return sum_s_; }
  [[nodiscard]] double min_s() const noexcept { return count_ == 0 ? 0.0 : min_s_; }
  [[nodiscard]] double max_s() const noexcept { return count_ == 0 ? 0.0 : max_s_; }

  /// The p-quantile (nearest rank), as the upper edge of its bin clamped to [min, max] (p = 0:
  /// the exact minimum); 0 when empty. p in [0, 1].
  [[nodiscard]] double quantile(double p) const noexcept {
    if (count_ == 0) return 0.0;
    const double clamped = p < 0.0 ? 0.0 : (p > 1.0 ? 1.0 : p);
    if (clamped == 0.0) return min_s_;  // exact
    auto rank = static_cast<std::uint64_t>(std::ceil(clamped * static_cast<double>(count_)));
    if (rank == 0) rank = 1;
    std::uint64_t seen = 0;
    for (int b = 0; b < kBins + 2; ++b) {
      seen += counts_[static_cast<std::size_t>(b)];
      if (seen >= rank) {
        const double edge = upper_edge_s(b);
        return edge < min_s_ ? min_s_ : (edge > max_s_ ? max_s_ : edge);
      }
    }
    return max_s_;
  }

  /// Values <= bound_s (for Prometheus-style cumulative buckets; exact at bin edges).
  [[nodiscard]] std::uint64_t count_at_most(double bound_s) const noexcept {
    std::uint64_t n = 0;
    for (int b = 0; b < kBins + 2 && upper_edge_s(b) <= bound_s * (1.0 + 1e-12); ++b) {
      n += counts_[static_cast<std::size_t>(b)];
    }
    return n;
  }

 private:
  /// 0: <= kMinS; 1..kBins: (kMinS g^(i-1), kMinS g^i]; kBins + 1: > kMaxS.
  static int bin_of(double v) noexcept {
    if (v <= kMinS) return 0;
    const int i = static_cast<int>(std::ceil(std::log(v / kMinS) / std::log(kGrowth) - 1e-12));
    return i > kBins ? kBins + 1 : (i < 1 ? 1 : i);
  }
  static double upper_edge_s(int bin) noexcept {
    if (bin == 0) return kMinS;
    if (bin > kBins) return INFINITY;
    return kMinS * std::pow(kGrowth, bin);
  }

  std::array<std::uint64_t, kBins + 2> counts_{};
  std::uint64_t count_ = 0;
  double sum_s_ = 0.0;
  double min_s_ = 0.0;
  double max_s_ = 0.0;
};

}  // namespace hitch::app
