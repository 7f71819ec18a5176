#pragma once
// The benches' timing line: per-call wall times [ns] reduced to the median, p90, p99 and maximum
// [us] (nearest-rank quantiles of the sorted sample), printed on one line.
#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <vector>

namespace bruce::bench {

/// Sorts `ns` (not empty) and prints "WHAT n=N  median M us  p90 .. us  p99 .. us  max .. us";
/// returns the median [us].
inline double reportTimes(const char* what, std::vector<double>& ns) {
  std::sort(ns.begin(), ns.end());
  auto q = [&](double p) {
    return ns[static_cast<std::size_t>(p * static_cast<double>(ns.size() - 1))] * 1e-3;
  };
  std::printf("%-28s n=%zu  median %.2f us  p90 %.2f us  p99 %.2f us  max %.2f us\n", what, ns.size(), q(0.5),
              q(0.9), q(0.99), ns.back() * 1e-3);
  return q(0.5);
}

}  // namespace bruce::bench
