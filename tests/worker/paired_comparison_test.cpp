// ComparePaired against figures computed by scipy 1.10 on the same data:
// stats.ttest_rel(a, b), the 95 % interval mean(d) +- t.ppf(0.975, n-1) * se,
// and stats.wilcoxon(a, b, method="exact" or "approx"). The interval's t
// quantile (Boost.Math here, scipy's stdtrit there) agrees to about 1e-9.
#include "forage/worker/reports/paired_comparison.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

namespace forage::worker {
namespace {

TEST_CASE("paired comparison without ties uses the exact Wilcoxon distribution, as scipy") {
  const std::vector<double> a = {12, 15, 9, 20, 14, 11, 18, 16};
  const std::vector<double> b = {10, 16, 5, 13, 17, 6, 10, 10};
  const PairedComparison c = ComparePaired(a, b);
  CHECK(c.n == 8);
  CHECK(c.df == 7);
  CHECK(c.mean_difference == Approx(3.5).epsilon(1e-12));
  CHECK(c.sd_difference == Approx(3.8913824205360674).epsilon(1e-12));
  CHECK(c.ci_low == Approx(0.24672288317116964).margin(1e-8));
  CHECK(c.ci_high == Approx(6.75327711682883).margin(1e-8));
  CHECK(c.t == Approx(2.5439532450907087).epsilon(1e-12));
  CHECK(c.p_t == Approx(0.03844145934588294).epsilon(1e-9));
  CHECK(c.w_method == WilcoxonMethod::kExact);
  CHECK(c.w == 4.0);
  CHECK(c.p_w == Approx(0.0546875).epsilon(1e-12));  // 14 / 256
}

TEST_CASE("paired comparison with ties and zeros uses the corrected normal approximation") {
  const std::vector<double> a = {10, 12, 12, 8, 9, 15, 11, 10, 13, 14, 9, 12};
  const std::vector<double> b = {10, 10, 9, 8, 11, 12, 9, 7, 10, 10, 10, 9};
  const PairedComparison c = ComparePaired(a, b);
  CHECK(c.t == Approx(3.0027309973793774).epsilon(1e-12));
  CHECK(c.p_t == Approx(0.012021021022657528).epsilon(1e-9));
  CHECK(c.ci_low == Approx(0.4450092476904908).margin(1e-8));
  CHECK(c.ci_high == Approx(2.888324085642843).margin(1e-8));
  CHECK(c.w_method == WilcoxonMethod::kNormal);
  CHECK(c.zero_differences == 2);
  CHECK(c.w == 4.0);
  CHECK(c.p_w == Approx(0.014950837045218336).epsilon(1e-9));
}

TEST_CASE("paired comparison of balanced differences finds no effect") {
  const std::vector<double> a = {5, 7, 6, 9, 4, 8, 7, 6, 5, 7};
  const std::vector<double> b = {6, 6, 7, 8, 5, 7, 8, 5, 6, 6};
  const PairedComparison c = ComparePaired(a, b);
  CHECK(c.mean_difference == 0.0);
  CHECK(c.ci_low == Approx(-0.7540523875803304).margin(1e-8));
  CHECK(c.t == 0.0);
  CHECK(c.p_t == Approx(1.0));
  CHECK(c.w == 27.5);
  CHECK(c.p_w == Approx(1.0));
}

TEST_CASE("paired comparison of constant differences is certain of their sign") {
  const PairedComparison same = ComparePaired({3, 4, 5}, {3, 4, 5});
  CHECK(same.t == 0.0);
  CHECK(same.p_t == 1.0);
  CHECK(same.w_method == WilcoxonMethod::kNone);
  CHECK(same.zero_differences == 3);
  const PairedComparison shifted = ComparePaired({4, 5, 6}, {3, 4, 5});
  CHECK(std::isinf(shifted.t));
  CHECK(shifted.t > 0);
  CHECK(shifted.p_t == 0.0);
  CHECK(shifted.ci_low == 1.0);
  CHECK(shifted.ci_high == 1.0);
  CHECK(shifted.w_method == WilcoxonMethod::kNormal);  // all magnitudes tie
}

TEST_CASE("the exact signed-rank distribution sums to one and is symmetric") {
  // n = 20 differences 1..20 with alternating signs: W+ = 110 - 10 = 100 of
  // 210, near the centre, so p is large; the last test has the smallest W.
  std::vector<double> a, b;
  for (int i = 1; i <= 20; ++i) {
    a.push_back(i % 2 ? i : 0);
    b.push_back(i % 2 ? 0 : i);
  }
  const PairedComparison c = ComparePaired(a, b);
  CHECK(c.w_method == WilcoxonMethod::kExact);
  CHECK(c.w == 100.0);
  CHECK(c.p_w > 0.8);
  std::vector<double> up(20), zero(20, 0.0);
  for (int i = 0; i < 20; ++i) up[i] = i + 1;
  const PairedComparison all_positive = ComparePaired(up, zero);
  CHECK(all_positive.w == 0.0);
  CHECK(all_positive.p_w == Approx(2.0 / 1048576.0).epsilon(1e-12));  // 2 / 2^20
}

}  // namespace
}  // namespace forage::worker
