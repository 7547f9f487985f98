// Pheromone waypoints (docs/model.md, Pheromones). Strength starts at 1 and
// decays as exp(-rate * age); a waypoint is gone once its strength is <=
// threshold. Every waypoint of a trial shares one decay rate (the genome's RPD),
// so in each nest's list the oldest waypoint always expires first: the lists
// are queues in creation order and expiry pops from the front.
//
// All waypoints live in one pool sized for the trial's target count (a
// waypoint is laid only after a pickup, so there are never more), so laying
// never allocates.
//
// With stored weights (profile CPFA_ARGOS, model.pheromone_refresh > 0) the
// lists keep CPFA-ARGoS's bookkeeping instead: each waypoint holds a weight,
// 1 when laid, that only Refresh() decays (by exp(-rate * time since its last
// refresh)) and expires; between refreshes strengths do not change, and
// Expire() does nothing.
#ifndef FORAGE_SIM_CORE_PHEROMONES_H_
#define FORAGE_SIM_CORE_PHEROMONES_H_

#include <cmath>
#include <vector>

#include "forage/sim_core/config.h"

namespace forage::sim {

class PheromoneLists {
 public:
  void Init(int nests, int capacity, double decay_rate, double threshold,
            bool stored_weights = false) {
    rate_ = decay_rate;
    threshold_ = threshold;
    stored_ = stored_weights;
    x_.assign(static_cast<size_t>(capacity), 0.0);
    y_.assign(static_cast<size_t>(capacity), 0.0);
    born_.assign(static_cast<size_t>(capacity), 0.0);
    weight_.assign(stored_ ? static_cast<size_t>(capacity) : 0, 1.0);
    next_.assign(static_cast<size_t>(capacity), -1);
    head_.assign(static_cast<size_t>(nests), -1);
    tail_.assign(static_cast<size_t>(nests), -1);
    used_ = 0;
  }

  double Strength(int w, double now) const {
    if (stored_) return weight_[static_cast<size_t>(w)];
    return std::exp(-rate_ * (now - born_[static_cast<size_t>(w)]));
  }

  // Lays a waypoint at p into `nest`'s list at time `now` (s); with stored
  // weights, `now` is when its first refresh starts decaying it from.
  void Lay(int nest, Point p, double now) {
    if (used_ >= static_cast<int>(x_.size())) return;  // cannot happen: one per pickup
    const int w = used_++;
    x_[static_cast<size_t>(w)] = p.x;
    y_[static_cast<size_t>(w)] = p.y;
    born_[static_cast<size_t>(w)] = now;
    if (stored_) weight_[static_cast<size_t>(w)] = 1.0;
    next_[static_cast<size_t>(w)] = -1;
    const size_t n = static_cast<size_t>(nest);
    if (tail_[n] >= 0) {
      next_[static_cast<size_t>(tail_[n])] = w;
    } else {
      head_[n] = w;
    }
    tail_[n] = w;
  }

  // Drops every waypoint of every nest whose strength is <= threshold at `now`
  // (a no-op with stored weights).
  void Expire(double now) {
    if (stored_) return;
    for (size_t n = 0; n < head_.size(); ++n) {
      while (head_[n] >= 0 && Strength(head_[n], now) <= threshold_) {
        head_[n] = next_[static_cast<size_t>(head_[n])];
      }
      if (head_[n] < 0) tail_[n] = -1;
    }
  }

  // Stored weights only: decays every waypoint's weight to time `now` (s) and
  // drops, wherever it stands in its list, each one whose weight is then <=
  // threshold. `born_` holds each waypoint's last refresh time.
  void Refresh(double now) {
    for (size_t n = 0; n < head_.size(); ++n) {
      int prev = -1;
      for (int w = head_[n]; w >= 0; w = next_[static_cast<size_t>(w)]) {
        const size_t ww = static_cast<size_t>(w);
        weight_[ww] *= std::exp(-rate_ * (now - born_[ww]));
        born_[ww] = now;
        if (weight_[ww] > threshold_) {
          prev = w;
        } else if (prev < 0) {
          head_[n] = next_[ww];
        } else {
          next_[static_cast<size_t>(prev)] = next_[ww];
        }
      }
      tail_[n] = prev;
    }
  }

  bool Empty(int nest) const { return head_[static_cast<size_t>(nest)] < 0; }

  // Roulette over `nest`'s live waypoints, proportional to current strength.
  // `u` is uniform in [0, 1). REQUIRES: Expire(now) was called, !Empty(nest).
  Point Pick(int nest, double now, double u) const {
    double total = 0.0;
    for (int w = head_[static_cast<size_t>(nest)]; w >= 0; w = next_[static_cast<size_t>(w)]) {
      total += Strength(w, now);
    }
    double x = u * total;
    int w = head_[static_cast<size_t>(nest)];
    for (;;) {
      const double s = Strength(w, now);
      const int nw = next_[static_cast<size_t>(w)];
      if (x < s || nw < 0) break;
      x -= s;
      w = nw;
    }
    return {x_[static_cast<size_t>(w)], y_[static_cast<size_t>(w)]};
  }

  bool stored_weights() const { return stored_; }

  // Each listed waypoint's time (when laid, or with stored weights when last
  // refreshed), in list order: with stored weights, later strengths depend on it.
  template <typename Visit>  // visit(time)
  void ForEachTime(Visit&& visit) const {
    for (size_t n = 0; n < head_.size(); ++n) {
      for (int w = head_[n]; w >= 0; w = next_[static_cast<size_t>(w)]) {
        visit(born_[static_cast<size_t>(w)]);
      }
    }
  }

  template <typename Visit>  // visit(nest, Point, strength)
  void ForEach(double now, Visit&& visit) const {
    for (size_t n = 0; n < head_.size(); ++n) {
      for (int w = head_[n]; w >= 0; w = next_[static_cast<size_t>(w)]) {
        const double s = Strength(w, now);
        if (s > threshold_) {
          visit(static_cast<int>(n), Point{x_[static_cast<size_t>(w)], y_[static_cast<size_t>(w)]},
                s);
        }
      }
    }
  }

 private:
  double rate_ = 0.0, threshold_ = 0.001;
  bool stored_ = false;
  std::vector<double> x_, y_, born_;
  std::vector<double> weight_;  // stored weights only
  std::vector<int> next_, head_, tail_;
  int used_ = 0;
};

// POIS(k, lambda) = exp(-lambda) * sum_{i=0..k} lambda^i / i!: the probability
// that a Poisson(lambda) variable is at most k (docs/model.md, The controller;
// the paper, section 3.2).
inline double PoissonCdf(int k, double lambda) {
  double term = 1.0, sum = 1.0;
  for (int i = 1; i <= k; ++i) {
    term *= lambda / i;
    sum += term;
  }
  return std::exp(-lambda) * sum;
}

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_PHEROMONES_H_
