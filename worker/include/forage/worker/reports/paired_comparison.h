// Paired comparison of two genomes on the same trials (common placements):
// the mean difference with its 95 % confidence interval, a paired t-test and
// a Wilcoxon signed-rank test. Pure functions of two equal-length samples;
// thread-safe.
#ifndef FORAGE_WORKER_REPORTS_PAIRED_COMPARISON_H_
#define FORAGE_WORKER_REPORTS_PAIRED_COMPARISON_H_

#include <string>
#include <vector>

namespace forage::worker {

// How the Wilcoxon p-value was computed.
enum class WilcoxonMethod {
  kExact,   // exact null distribution: n <= 50 differences, no zero and no tie
  kNormal,  // normal approximation with the tie correction, zero differences dropped
  kNone,    // every difference is zero: no test
};

struct PairedComparison {
  int n = 0;  // pairs
  double mean_a = 0, sd_a = 0, mean_b = 0, sd_b = 0;
  // Of d = a - b: mean, sample sd and the two-sided 95 % t interval of the mean.
  double mean_difference = 0, sd_difference = 0, ci_low = 0, ci_high = 0;
  // Paired t-test, two-sided: t = mean(d) / (sd(d) / sqrt(n)), df = n - 1.
  // All differences equal: the sign of the mean is certain, so t is 0 (p = 1)
  // when they are all zero and +-infinity (p = 0) otherwise.
  double t = 0, p_t = 1;
  int df = 0;
  // Wilcoxon signed-rank, two-sided: W = min(W+, W-) over the non-zero
  // differences ranked by magnitude (mid-ranks for ties), without continuity
  // correction, as scipy.stats.wilcoxon(a, b, method=...) computes it.
  double w = 0, p_w = 1;
  int zero_differences = 0;
  WilcoxonMethod w_method = WilcoxonMethod::kNone;
};

// REQUIRES: a.size() == b.size() >= 2 and every value finite.
PairedComparison ComparePaired(const std::vector<double>& a, const std::vector<double>& b);

// "exact", "normal approximation" or "none".
const char* WilcoxonMethodName(WilcoxonMethod method);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_REPORTS_PAIRED_COMPARISON_H_
