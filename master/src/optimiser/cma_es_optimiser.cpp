#include "cma_es_optimiser.h"

#include <algorithm>
#include <cmath>

#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"

namespace forage::master {

namespace {

// CMA-ES's stream, apart from the GA's and from every trial seed domain.
constexpr uint64_t kCmaEsStream = 0xC3A0000000000000ull;
// A distribution this narrow (sampling sd over the gene's range) has
// converged whatever the fitness says.
constexpr double kTolX = 1e-3;
constexpr double kMaxCondition = 1e14;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Hansen's stagnation rule for IPOP (BBOB 2009): over the last 20 % of the
// start's generations, but at least 120 + 30 n / lambda of them, the median
// of the latest 30 % of the generations' best and median fitness is no
// better than that of the earliest 30 %.
bool Stagnated(const std::vector<double>& best, const std::vector<double>& median, int lambda) {
  const size_t least = 120 + static_cast<size_t>(std::ceil(30.0 * CmaEs::kN / lambda));
  const size_t window = std::min<size_t>(20000, std::max(least, best.size() / 5));
  if (best.size() < window) return false;
  const auto no_better = [window](const std::vector<double>& h) {
    const size_t part = std::max<size_t>(1, window * 3 / 10);
    const auto begin = h.end() - static_cast<std::ptrdiff_t>(window);
    const std::vector<double> early(begin, begin + static_cast<std::ptrdiff_t>(part));
    const std::vector<double> late(h.end() - static_cast<std::ptrdiff_t>(part), h.end());
    return Median(late) <= Median(early);
  };
  return no_better(best) && no_better(median);
}

std::string Decimal(double v, int digits) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

}  // namespace

int DefaultCmaEsLambda() {
  return 4 + static_cast<int>(std::floor(3 * std::log(static_cast<double>(CmaEs::kN))));
}

CmaEsOptimiser::CmaEsOptimiser(const GaParams& params, uint64_t run_seed)
    : params_(params), run_seed_(run_seed), rng_(sim::MixSeed(run_seed, kCmaEsStream)) {}

sim::Genome CmaEsOptimiser::Phenotype(const CmaEs::Vector& x) const {
  const sim::GenomeBounds& b = params_.bounds;
  double genes[sim::kGenomeSize];
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const double u = Reflect(x(i), 0.0, 1.0);
    // Clamped as well: lo + 1 x (hi - lo) may round past hi.
    genes[i] = std::clamp(b.lower[i] + u * (b.upper[i] - b.lower[i]), b.lower[i], b.upper[i]);
  }
  return sim::GenomeFromArray(genes);
}

void CmaEsOptimiser::StartDistribution(int lambda) {
  GaParams one = params_;
  one.population = 1;
  double genes[sim::kGenomeSize];
  sim::GenomeToArray(InitialPopulation(one, rng_).front(), genes);
  CmaEs::Vector mean;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    mean(i) =
        (genes[i] - params_.bounds.lower[i]) / (params_.bounds.upper[i] - params_.bounds.lower[i]);
  }
  cma_ = CmaEs(lambda, mean, params_.cma_es.initial_sigma);
  generation_best_.clear();
  generation_median_.clear();
}

void CmaEsOptimiser::SamplePopulation() {
  cma_.Sample(rng_);
  BuildPopulation();
}

void CmaEsOptimiser::BuildPopulation() {
  population_.clear();
  population_.push_back(Phenotype(cma_.mean()));
  for (int k = 0; k < cma_.lambda(); ++k) population_.push_back(Phenotype(cma_.Point(k)));
  has_next_ = true;
}

void CmaEsOptimiser::Start() {
  rng_ = sim::Rng(sim::MixSeed(run_seed_, kCmaEsStream));
  restart_ = 0;
  start_generation_ = 0;
  evaluations_ = 0;
  event_.clear();
  StartDistribution(params_.cma_es.population > 0 ? params_.cma_es.population
                                                  : DefaultCmaEsLambda());
  SamplePopulation();
}

std::string CmaEsOptimiser::RestartReason(const GenerationStats& stats) const {
  const double sd = cma_.MaxStandardDeviation();
  if (sd <= params_.diversity_threshold && ConvergenceRatio(stats) >= params_.convergence_ratio) {
    return "converged (sampling sd " + Decimal(sd, 3) + " of the range, mean/best " +
           Decimal(ConvergenceRatio(stats), 3) + ")";
  }
  if (sd <= kTolX) return "converged (sampling sd " + Decimal(sd, 3) + " of the range)";
  if (cma_.ConditionNumber() > kMaxCondition) return "ill-conditioned covariance";
  if (Stagnated(generation_best_, generation_median_, cma_.lambda())) {
    return "stagnated over " + std::to_string(generation_best_.size()) + " generations";
  }
  return "";
}

StopReason CmaEsOptimiser::Tell(const GenerationStats& stats, const std::vector<double>& fitness) {
  evaluations_ += static_cast<int64_t>(fitness.size());
  sampled_mean_ = cma_.mean();
  sampled_sigma_ = cma_.sigma();
  sampled_lambda_ = cma_.lambda();
  // Individual 0 is the mean: it is measured, not learnt from.
  const std::vector<double> samples(fitness.begin() + 1, fitness.end());
  generation_best_.push_back(*std::max_element(samples.begin(), samples.end()));
  generation_median_.push_back(Median(samples));
  cma_.Update(samples);
  has_next_ = false;
  event_.clear();
  if (stats.generation + 1 >= proto::kMaxGenerations) return StopReason::kGenerationLimit;

  const std::string restart = RestartReason(stats);
  int lambda = cma_.lambda();
  if (!restart.empty()) {
    if (restart_ >= params_.cma_es.max_restarts) {
      event_ = restart + "; no restart left";
      return StopReason::kRestartsUsed;
    }
    lambda = std::min(proto::kMaxPopulation - 1,
                      static_cast<int>(std::ceil(lambda * params_.cma_es.population_growth)));
  }
  if (evaluations_ + lambda + 1 > EvaluationBudget(params_)) {
    event_ = "the next generation's " + std::to_string(lambda + 1) +
             " evaluations would exceed the budget";
    return StopReason::kEvaluationBudget;
  }
  if (!restart.empty()) {
    ++restart_;
    start_generation_ = stats.generation + 1;
    StartDistribution(lambda);
    event_ = "restart " + std::to_string(restart_) + " after " + restart + ", lambda " +
             std::to_string(lambda);
  }
  SamplePopulation();
  return StopReason::kContinue;
}

void CmaEsOptimiser::SaveState(pb::Checkpoint* cp) const {
  pb::CmaEsState* state = cp->mutable_cma_es();
  cma_.ToState(state);
  if (has_next_) {
    for (const sim::Genome& g : population_) *cp->add_next_population() = proto::FromGenome(g);
  } else {
    state->clear_next_steps();  // the run stopped: there is no next generation
  }
  uint64_t words[4];
  rng_.GetState(words);
  for (uint64_t w : words) cp->add_rng_state(w);
  state->set_restart(restart_);
  state->set_start_generation(start_generation_);
  for (double v : generation_best_) state->add_generation_best(v);
  for (double v : generation_median_) state->add_generation_median(v);
  state->set_evaluations(evaluations_);
  state->set_event(event_);
  for (int i = 0; i < CmaEs::kN; ++i) state->add_sampled_mean(sampled_mean_(i));
  state->set_sampled_sigma(sampled_sigma_);
  state->set_sampled_lambda(sampled_lambda_);
}

bool CmaEsOptimiser::Restore(const pb::Checkpoint& cp, std::string* error) {
  const std::string where = "the checkpoint of generation " + std::to_string(cp.generation());
  if (!cp.has_cma_es() || cp.rng_state_size() != 4) {
    *error = where + (cp.has_cma_es() ? " has no stream state"
                                      : " is a GA run's, and the config names CMA-ES");
    return false;
  }
  const pb::CmaEsState& state = cp.cma_es();
  if (!CmaEs::FromState(state, &cma_, error)) {
    *error = where + ": " + *error;
    return false;
  }
  uint64_t words[4];
  for (int i = 0; i < 4; ++i) words[i] = cp.rng_state(i);
  rng_.SetState(words);
  restart_ = state.restart();
  start_generation_ = state.start_generation();
  generation_best_.assign(state.generation_best().begin(), state.generation_best().end());
  generation_median_.assign(state.generation_median().begin(), state.generation_median().end());
  evaluations_ = state.evaluations();
  event_ = state.event();
  for (int i = 0; i < CmaEs::kN && i < state.sampled_mean_size(); ++i) {
    sampled_mean_(i) = state.sampled_mean(i);
  }
  sampled_sigma_ = state.sampled_sigma();
  sampled_lambda_ = state.sampled_lambda();
  BuildPopulation();
  bool same = cp.next_population_size() == static_cast<int>(population_.size());
  for (int k = 0; same && k < cp.next_population_size(); ++k) {
    same = cp.next_population(k).SerializeAsString() ==
           proto::FromGenome(population_[static_cast<size_t>(k)]).SerializeAsString();
  }
  if (!same) {
    *error = where + ": its next generation is not the one its CMA-ES state samples";
    return false;
  }
  return true;
}

int CmaEsOptimiser::GenerationLimit() const {
  const int lambda =
      params_.cma_es.population > 0 ? params_.cma_es.population : DefaultCmaEsLambda();
  return static_cast<int>(std::max<int64_t>(0, EvaluationBudget(params_) / (lambda + 1) - 1));
}

}  // namespace forage::master
