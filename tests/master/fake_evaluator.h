// A stand-in for the workers in tests of the GA and the Evolution: each
// trial's deliveries are a deterministic function of the genome and the trial
// seed, so every run of the same tasks gets the same answers, in whatever
// order they are delivered. It can be told to fail after a number of results
// (as a run that is interrupted), and it records what it was asked.
#ifndef FORAGE_TESTS_MASTER_FAKE_EVALUATOR_H_
#define FORAGE_TESTS_MASTER_FAKE_EVALUATOR_H_

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "forage/master/dispatch/evaluator.h"
#include "forage/master/store/run_store.h"

namespace forage::testing {

// Deliveries of one fake trial: a smooth hill over the genome (highest near
// pss 0.7, prn 0.01, ...) plus a little seed-dependent noise, never negative.
inline int FakeDeliveries(const pb::Genome& g, uint64_t seed) {
  const auto sq = [](double x) { return x * x; };
  const double score = 2.0 - sq((g.pss() - 0.7) / 0.5) - sq(g.prn() / 0.05 - 0.2) -
                       sq(g.usv() / 1.5707963267948966 - 0.1) - sq(g.risd() / 2.0 - 0.1) -
                       sq(g.rsf() / 20.0 - 0.3) - sq(g.rlp() / 20.0 - 0.2) - sq(g.rpd() - 0.05);
  const int d = static_cast<int>(std::floor(50.0 * score)) + static_cast<int>(seed % 5);
  return std::max(0, d);
}

// The trials of a fake evaluation, one per seed, in order.
inline pb::TrialMetricsList FakeTrials(const pb::Genome& genome,
                                       const std::vector<uint64_t>& seeds) {
  pb::TrialMetricsList list;
  for (uint64_t seed : seeds) {
    pb::TrialMetrics* t = list.add_trials();
    const int d = FakeDeliveries(genome, seed);
    t->set_deliveries(d);
    t->set_pickups(d);
    t->set_robot_count(1);
    t->set_seed(seed);
  }
  return list;
}

class FakeEvaluator : public master::Evaluator {
 public:
  enum class Order { kInOrder, kReversed };

  // `fail_after`: how many results it delivers in all (over every batch)
  // before Evaluate fails; -1 never fails.
  explicit FakeEvaluator(int fail_after = -1, Order order = Order::kInOrder)
      : fail_after_(fail_after), order_(order) {}

  bool Evaluate(const std::vector<master::EvalTask>& tasks, const master::ResultSink& sink,
                std::string* error) override {
    ++batches_;
    std::vector<size_t> positions(tasks.size());
    for (size_t i = 0; i < tasks.size(); ++i) positions[i] = i;
    if (order_ == Order::kReversed) std::reverse(positions.begin(), positions.end());
    for (size_t pos : positions) {
      if (fail_after_ >= 0 && delivered_ >= fail_after_) {
        *error = "fake evaluator failure after " + std::to_string(delivered_) + " results";
        return false;
      }
      const master::EvalTask& task = tasks[pos];
      master::EvalResult r;
      r.generation = task.generation;
      r.individual = task.individual;
      r.trials = FakeTrials(task.genome, task.seeds);
      r.fitness = master::MeanFitness(r.trials, sim::FitnessCount::kDeliveries);
      r.worker = "fake";
      r.seconds = 0.0;
      evaluated_.emplace_back(task.generation, task.individual);
      ++delivered_;
      if (!sink(r, error)) return false;
    }
    return true;
  }

  int batches() const { return batches_; }
  int delivered() const { return delivered_; }
  // (generation, individual) of every result delivered, in delivery order.
  const std::vector<std::pair<int, int>>& evaluated() const { return evaluated_; }

 private:
  int fail_after_;
  Order order_;
  int batches_ = 0;
  int delivered_ = 0;
  std::vector<std::pair<int, int>> evaluated_;
};

// A new run store for the Evolution's tests: run id `run_id`, the config
// `config_text` (what exports and verify read), seed `seed`. REQUIREs success.
inline std::unique_ptr<master::RunStore> NewFakeStore(const std::string& dir,
                                                      const std::string& run_id,
                                                      const std::string& config_text,
                                                      uint64_t seed) {
  master::RunInfo info;
  info.run_id = run_id;
  info.config_name = "fake.textproto";
  info.config_text = config_text;
  info.seed = seed;
  info.build_id = "test";
  info.created_utc = "2000-01-01T00:00:00Z";
  std::string error;
  std::unique_ptr<master::RunStore> store = master::RunStore::Create(dir, info, &error);
  INFO(error);
  REQUIRE(store);
  return store;
}

}  // namespace forage::testing

#endif  // FORAGE_TESTS_MASTER_FAKE_EVALUATOR_H_
