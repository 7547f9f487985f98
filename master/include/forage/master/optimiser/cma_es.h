// The covariance matrix adaptation evolution strategy (CMA-ES) of Hansen's
// tutorial ("The CMA Evolution Strategy: A Tutorial", 2016), maximising, on
// the seven genes normalised to [0, 1]: weighted recombination of the best
// half, cumulative step-size adaptation, and the rank-one and rank-mu
// covariance updates, with the tutorial's default constants (docs/optimisers.md).
//
// This class is the distribution alone: it samples steps and learns from
// their fitness. Restarts, bounds, the budget and the checkpoint are the
// CmaEsOptimiser's (cma_es_optimiser.h). Every random draw comes from the Rng
// the caller passes, in a fixed order (sample by sample, gene by gene), and
// the arithmetic is in a fixed order too, so the same state and fitness give
// the same next state bit for bit.
#ifndef FORAGE_MASTER_OPTIMISER_CMA_ES_H_
#define FORAGE_MASTER_OPTIMISER_CMA_ES_H_

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "forage/proto/wire.pb.h"
#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"

namespace forage::master {

class CmaEs {
 public:
  static constexpr int kN = sim::kGenomeSize;
  using Vector = Eigen::Matrix<double, kN, 1>;
  using Matrix = Eigen::Matrix<double, kN, kN>;

  CmaEs() = default;  // no distribution yet: assign one before use
  // A fresh start: mean `mean`, step size `sigma`, C = I, both paths 0.
  // REQUIRES: lambda >= 2, sigma > 0.
  CmaEs(int lambda, const Vector& mean, double sigma);

  // Draws lambda() new steps y ~ N(0, C) (a point is mean + sigma y).
  void Sample(sim::Rng& rng);
  int lambda() const { return lambda_; }
  const std::vector<Vector>& steps() const { return steps_; }
  Vector Point(int k) const { return mean_ + sigma_ * steps_[static_cast<size_t>(k)]; }

  // Learns from the fitness of steps() (same order; higher is better; ties
  // rank in sample order) and moves the distribution. REQUIRES:
  // fitness.size() == lambda().
  void Update(const std::vector<double>& fitness);

  const Vector& mean() const { return mean_; }
  double sigma() const { return sigma_; }
  const Matrix& covariance() const { return c_; }
  // The largest sampling standard deviation of a gene, sigma x sqrt(max C_ii),
  // in units of the gene's range.
  double MaxStandardDeviation() const;
  // Largest over smallest eigenvalue of C; infinity when C lost positive definiteness.
  double ConditionNumber() const;
  int updates() const { return updates_; }  // since the start

  // The state as a checkpoint keeps it (mean, sigma, C, paths, lambda, the
  // steps), and back. FromState fails, with *error, on a state of the wrong shape.
  void ToState(pb::CmaEsState* state) const;
  [[nodiscard]] static bool FromState(const pb::CmaEsState& state, CmaEs* out, std::string* error);

 private:
  void SetConstants();
  void Decompose();  // B and D of C

  int lambda_ = 0, mu_ = 0;
  std::vector<double> weights_;  // mu positive recombination weights, summing to 1
  double mu_eff_ = 0, c_sigma_ = 0, d_sigma_ = 0, c_c_ = 0, c_1_ = 0, c_mu_ = 0, chi_n_ = 0;

  Vector mean_ = Vector::Zero();
  double sigma_ = 0;
  Matrix c_ = Matrix::Identity();
  Vector path_c_ = Vector::Zero(), path_sigma_ = Vector::Zero();
  Matrix b_ = Matrix::Identity();  // eigenvectors of C, by column
  Vector d_ = Vector::Ones();      // square roots of its eigenvalues
  Vector eigenvalues_ = Vector::Ones();
  std::vector<Vector> steps_;
  int updates_ = 0;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_OPTIMISER_CMA_ES_H_
