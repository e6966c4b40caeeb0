#pragma once

#include <vector>

namespace ralc::common {

// Summary of a sample of measurements (e.g. latencies in microseconds).
struct SampleSummary {
  std::size_t count = 0;
  double min = 0;
  double median = 0;
  double p90 = 0;
  double p99 = 0;
  double max = 0;
  double mean = 0;
};

// Quantile q in [0, 1] by linear interpolation between order statistics (type 7, as numpy's default).
// `sorted` must be sorted ascending and non-empty.
double Quantile(const std::vector<double>& sorted, double q);

// Summarizes `values` (copied and sorted). An empty input gives a zero summary with count 0.
SampleSummary Summarize(std::vector<double> values);

}  // namespace ralc::common
