#include "forage/worker/reports/paired_comparison.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <numeric>

#include "forage/worker/reports/trial_summary.h"

namespace forage::worker {

namespace {

// The exact two-sided test is used up to this many differences, as scipy does;
// beyond it the normal approximation is accurate and the counts would exceed
// what a double holds exactly (2^n).
constexpr int kMaxExactPairs = 50;

// Mid-ranks (1-based) of `v`, and the sizes of its groups of tied values.
std::vector<double> MidRanks(const std::vector<double>& v, std::vector<int>* tie_sizes) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return v[i] < v[j]; });
  std::vector<double> ranks(v.size());
  for (size_t start = 0; start < order.size();) {
    size_t end = start + 1;
    while (end < order.size() && v[order[end]] == v[order[start]]) ++end;
    // Positions start..end-1 hold ranks start+1..end; each gets their mean.
    const double mid = (static_cast<double>(start + 1) + static_cast<double>(end)) / 2.0;
    for (size_t k = start; k < end; ++k) ranks[order[k]] = mid;
    if (end - start > 1) tie_sizes->push_back(static_cast<int>(end - start));
    start = end;
  }
  return ranks;
}

// P(W+ = k) for k = 0 .. n(n+1)/2 under the null: each of the ranks 1..n is
// positive with probability 1/2. Counted by adding one rank at a time.
std::vector<double> SignedRankPmf(int n) {
  const int max = n * (n + 1) / 2;
  std::vector<double> count(static_cast<size_t>(max) + 1, 0.0);
  count[0] = 1.0;
  for (int rank = 1; rank <= n; ++rank) {
    for (int k = rank * (rank + 1) / 2; k >= rank; --k) count[k] += count[k - rank];
  }
  const double total = std::ldexp(1.0, n);
  for (double& c : count) c /= total;
  return count;
}

void Wilcoxon(const std::vector<double>& d, PairedComparison* out) {
  std::vector<double> nonzero;
  for (double x : d) {
    if (x != 0.0) nonzero.push_back(x);
  }
  out->zero_differences = static_cast<int>(d.size() - nonzero.size());
  if (nonzero.empty()) {
    out->w_method = WilcoxonMethod::kNone;
    out->w = 0.0;
    out->p_w = 1.0;
    return;
  }
  std::vector<double> magnitude;
  for (double x : nonzero) magnitude.push_back(std::fabs(x));
  std::vector<int> ties;
  const std::vector<double> ranks = MidRanks(magnitude, &ties);
  double plus = 0.0, minus = 0.0;
  for (size_t i = 0; i < nonzero.size(); ++i) (nonzero[i] > 0 ? plus : minus) += ranks[i];
  out->w = std::min(plus, minus);
  const int n = static_cast<int>(nonzero.size());
  if (out->zero_differences == 0 && ties.empty() && n <= kMaxExactPairs) {
    out->w_method = WilcoxonMethod::kExact;
    const std::vector<double> pmf = SignedRankPmf(n);
    const int w_plus = static_cast<int>(plus);  // an integer: no ties
    const double p_less = std::accumulate(pmf.begin(), pmf.begin() + w_plus + 1, 0.0);
    const double p_greater = std::accumulate(pmf.begin() + w_plus, pmf.end(), 0.0);
    out->p_w = std::min(1.0, 2.0 * std::min(p_less, p_greater));
    return;
  }
  out->w_method = WilcoxonMethod::kNormal;
  const double nn = n;
  const double mean = nn * (nn + 1.0) / 4.0;
  double variance24 = nn * (nn + 1.0) * (2.0 * nn + 1.0);
  for (int t : ties) variance24 -= 0.5 * t * (static_cast<double>(t) * t - 1.0);
  const double z = (out->w - mean) / std::sqrt(variance24 / 24.0);
  out->p_w = 2.0 * boost::math::cdf(boost::math::complement(boost::math::normal(), std::fabs(z)));
}

}  // namespace

PairedComparison ComparePaired(const std::vector<double>& a, const std::vector<double>& b) {
  PairedComparison c;
  c.n = static_cast<int>(a.size());
  c.df = c.n - 1;
  // Every value is finite (the REQUIRES), so Summarize uses them all.
  const Stat sa = Summarize(a), sb = Summarize(b);
  c.mean_a = sa.mean;
  c.sd_a = sa.sd;
  c.mean_b = sb.mean;
  c.sd_b = sb.sd;
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  const Stat sd = Summarize(d);
  c.mean_difference = sd.mean;
  c.sd_difference = sd.sd;

  const boost::math::students_t t_distribution(c.df);
  const double se = c.sd_difference / std::sqrt(static_cast<double>(c.n));
  const double half_width = boost::math::quantile(t_distribution, 0.975) * se;
  c.ci_low = c.mean_difference - half_width;
  c.ci_high = c.mean_difference + half_width;
  if (se > 0.0) {
    c.t = c.mean_difference / se;
    c.p_t = 2.0 * boost::math::cdf(boost::math::complement(t_distribution, std::fabs(c.t)));
  } else if (c.mean_difference == 0.0) {
    c.t = 0.0;
    c.p_t = 1.0;
  } else {
    c.t = std::copysign(INFINITY, c.mean_difference);
    c.p_t = 0.0;
  }
  Wilcoxon(d, &c);
  return c;
}

const char* WilcoxonMethodName(WilcoxonMethod method) {
  switch (method) {
    case WilcoxonMethod::kExact:
      return "exact";
    case WilcoxonMethod::kNormal:
      return "normal approximation";
    case WilcoxonMethod::kNone:
      return "none";
  }
  return "?";
}

}  // namespace forage::worker
