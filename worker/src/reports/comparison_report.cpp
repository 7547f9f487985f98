#include "forage/worker/reports/comparison_report.h"

#include <cmath>
#include <cstdio>

#include "forage/proto/json_document.h"
#include "forage/worker/reports/paired_comparison.h"
#include "forage/worker/reports/trial_summary.h"

namespace forage::worker {

namespace {

std::vector<double> Counts(const ComparedRun& run, sim::FitnessCount count) {
  std::vector<double> out;
  for (const sim::TrialMetrics& m : run.trials) out.push_back(m.Fitness(count));
  return out;
}

void Describe(const ComparedRun& run, pb::ComparedGenome* out) {
  out->set_source(run.source);
  *out->mutable_genome() = run.genome;
  ToProto(Summarize(Counts(run, sim::FitnessCount::kDeliveries)), out->mutable_deliveries());
  ToProto(Summarize(Counts(run, sim::FitnessCount::kPickups)), out->mutable_pickups());
}

const pb::FigureSummary& FitnessSummary(const pb::ComparisonReport& r,
                                        const pb::ComparedGenome& g) {
  return r.fitness_count() == sim::FitnessCountNoun(sim::FitnessCount::kPickups) ? g.pickups()
                                                                                 : g.deliveries();
}

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

// p-values: fixed notation down to 0.0001, then scientific.
std::string P(double p) { return p >= 1e-4 ? Format("%.4f", p) : Format("%.2e", p); }

}  // namespace

pb::ComparisonReport MakeComparisonReport(const ComparedRun& a, const ComparedRun& b,
                                          const std::vector<uint64_t>& seeds,
                                          sim::FitnessCount count) {
  pb::ComparisonReport report;
  report.set_schema(proto::kCompareSchema);
  report.set_fitness_count(sim::FitnessCountNoun(count));
  Describe(a, report.mutable_a());
  Describe(b, report.mutable_b());
  for (size_t i = 0; i < seeds.size(); ++i) {
    pb::TrialPair* pair = report.add_trials();
    pair->set_trial(static_cast<int32_t>(i));
    pair->set_seed(seeds[i]);
    pair->set_deliveries_a(a.trials[i].deliveries);
    pair->set_deliveries_b(b.trials[i].deliveries);
    pair->set_pickups_a(a.trials[i].pickups);
    pair->set_pickups_b(b.trials[i].pickups);
  }
  const PairedComparison c = ComparePaired(Counts(a, count), Counts(b, count));
  pb::ComparisonReport::Difference* d = report.mutable_difference();
  d->set_mean(c.mean_difference);
  d->set_sd(c.sd_difference);
  d->set_ci95_low(c.ci_low);
  d->set_ci95_high(c.ci_high);
  pb::ComparisonReport::PairedT* t = report.mutable_paired_t_test();
  t->set_t(c.t);
  t->set_df(c.df);
  t->set_p(c.p_t);
  pb::ComparisonReport::Wilcoxon* w = report.mutable_wilcoxon();
  w->set_w(c.w);
  if (c.w_method != WilcoxonMethod::kNone) w->set_p(c.p_w);
  w->set_method(WilcoxonMethodName(c.w_method));
  w->set_zero_differences(c.zero_differences);
  return report;
}

std::string FormatComparisonText(const pb::ComparisonReport& r) {
  std::string out = r.config() + " (" + r.algorithm() + "), " + std::to_string(r.trials_size()) +
                    " paired trials (the same placements for both genomes), seed " +
                    std::to_string(r.seed()) + "\n" + r.fitness_count() +
                    " per trial (the fitness count), mean ± sd:\n";
  const pb::FigureSummary &fa = FitnessSummary(r, r.a()), &fb = FitnessSummary(r, r.b());
  out += "  A  " + Format("%10.2f ± %.2f", fa.mean(), fa.sd()) + "   " + r.a().source() + "\n";
  out += "  B  " + Format("%10.2f ± %.2f", fb.mean(), fb.sd()) + "   " + r.b().source() + "\n";
  const auto& d = r.difference();
  out += "A - B: " + Format("%.2f, 95 %% CI [%.2f, %.2f]", d.mean(), d.ci95_low(), d.ci95_high()) +
         Format(" (sd of the differences %.2f)\n", d.sd());
  const auto& t = r.paired_t_test();
  out += "paired t-test: t = " + Format("%.3f", t.t()) + ", df = " + std::to_string(t.df()) +
         ", p = " + P(t.p()) + "\n";
  const auto& w = r.wilcoxon();
  out += "Wilcoxon signed-rank: ";
  if (!w.has_p()) {
    out += "every difference is zero, no test\n";
  } else {
    out += "W = " + Format("%g", w.w()) + ", p = " + P(w.p()) + " (" + w.method();
    if (w.zero_differences() > 0) {
      out += ", " + std::to_string(w.zero_differences()) + " zero differences dropped";
    }
    out += ")\n";
  }
  return out;
}

}  // namespace forage::worker
