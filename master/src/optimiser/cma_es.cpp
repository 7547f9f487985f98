#include "forage/master/optimiser/cma_es.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace forage::master {

CmaEs::CmaEs(int lambda, const Vector& mean, double sigma)
    : lambda_(lambda), mean_(mean), sigma_(sigma) {
  SetConstants();
}

// The tutorial's defaults (its Table 1), for positive weights only.
void CmaEs::SetConstants() {
  const double n = kN;
  mu_ = lambda_ / 2;
  weights_.assign(static_cast<size_t>(mu_), 0.0);
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < mu_; ++i) {
    weights_[static_cast<size_t>(i)] = std::log((lambda_ + 1) / 2.0) - std::log(i + 1.0);
    sum += weights_[static_cast<size_t>(i)];
  }
  for (double& w : weights_) {
    w /= sum;
    sum_sq += w * w;
  }
  mu_eff_ = 1.0 / sum_sq;
  c_sigma_ = (mu_eff_ + 2) / (n + mu_eff_ + 5);
  d_sigma_ = 1 + 2 * std::max(0.0, std::sqrt((mu_eff_ - 1) / (n + 1)) - 1) + c_sigma_;
  c_c_ = (4 + mu_eff_ / n) / (n + 4 + 2 * mu_eff_ / n);
  c_1_ = 2 / ((n + 1.3) * (n + 1.3) + mu_eff_);
  c_mu_ = std::min(1 - c_1_, 2 * (mu_eff_ - 2 + 1 / mu_eff_) / ((n + 2) * (n + 2) + mu_eff_));
  chi_n_ = std::sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n));
}

void CmaEs::Decompose() {
  Eigen::SelfAdjointEigenSolver<Matrix> solver(c_);
  b_ = solver.eigenvectors();
  eigenvalues_ = solver.eigenvalues();
  // A non-positive eigenvalue (lost definiteness) samples along it with a
  // tiny spread; ConditionNumber() reports it, and the optimiser restarts.
  for (int i = 0; i < kN; ++i) d_(i) = std::sqrt(std::max(eigenvalues_(i), 1e-300));
}

void CmaEs::Sample(sim::Rng& rng) {
  steps_.assign(static_cast<size_t>(lambda_), Vector::Zero());
  for (Vector& y : steps_) {
    Vector z;
    for (int i = 0; i < kN; ++i) z(i) = rng.Normal();
    y = b_ * d_.cwiseProduct(z);
  }
}

void CmaEs::Update(const std::vector<double>& fitness) {
  std::vector<int> order(static_cast<size_t>(lambda_));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return fitness[static_cast<size_t>(a)] > fitness[static_cast<size_t>(b)];
  });
  Vector y_w = Vector::Zero();
  for (int i = 0; i < mu_; ++i) {
    y_w += weights_[static_cast<size_t>(i)] *
           steps_[static_cast<size_t>(order[static_cast<size_t>(i)])];
  }
  mean_ += sigma_ * y_w;

  // C^(-1/2) y_w = B D^-1 B^T y_w.
  const Vector whitened = b_ * (b_.transpose() * y_w).cwiseQuotient(d_);
  path_sigma_ =
      (1 - c_sigma_) * path_sigma_ + std::sqrt(c_sigma_ * (2 - c_sigma_) * mu_eff_) * whitened;
  ++updates_;
  const double norm_ps = path_sigma_.norm();
  const double decay = 1 - std::pow(1 - c_sigma_, 2.0 * updates_);
  const bool h_sigma = norm_ps / std::sqrt(decay) < (1.4 + 2.0 / (kN + 1)) * chi_n_;
  path_c_ = (1 - c_c_) * path_c_ + (h_sigma ? std::sqrt(c_c_ * (2 - c_c_) * mu_eff_) : 0.0) * y_w;

  Matrix rank_mu = Matrix::Zero();
  for (int i = 0; i < mu_; ++i) {
    const Vector& y = steps_[static_cast<size_t>(order[static_cast<size_t>(i)])];
    rank_mu += weights_[static_cast<size_t>(i)] * (y * y.transpose());
  }
  const double lost = h_sigma ? 0.0 : c_1_ * c_c_ * (2 - c_c_);
  c_ = (1 - c_1_ - c_mu_ + lost) * c_ + c_1_ * (path_c_ * path_c_.transpose()) + c_mu_ * rank_mu;
  sigma_ *= std::exp((c_sigma_ / d_sigma_) * (norm_ps / chi_n_ - 1));
  Decompose();
}

double CmaEs::MaxStandardDeviation() const { return sigma_ * std::sqrt(c_.diagonal().maxCoeff()); }

double CmaEs::ConditionNumber() const {
  const double lo = eigenvalues_.minCoeff();
  if (!(lo > 0)) return std::numeric_limits<double>::infinity();
  return eigenvalues_.maxCoeff() / lo;
}

void CmaEs::ToState(pb::CmaEsState* state) const {
  state->clear_mean();
  state->clear_covariance();
  state->clear_path_c();
  state->clear_path_sigma();
  state->clear_next_steps();
  for (int i = 0; i < kN; ++i) {
    state->add_mean(mean_(i));
    state->add_path_c(path_c_(i));
    state->add_path_sigma(path_sigma_(i));
    for (int j = 0; j < kN; ++j) state->add_covariance(c_(i, j));
  }
  state->set_sigma(sigma_);
  state->set_lambda(lambda_);
  state->set_updates(updates_);
  for (const Vector& y : steps_) {
    for (int i = 0; i < kN; ++i) state->add_next_steps(y(i));
  }
}

bool CmaEs::FromState(const pb::CmaEsState& state, CmaEs* out, std::string* error) {
  const int n = kN;
  if (state.mean_size() != n || state.path_c_size() != n || state.path_sigma_size() != n ||
      state.covariance_size() != n * n || state.lambda() < 2 || !(state.sigma() > 0) ||
      state.next_steps_size() != state.lambda() * n || state.updates() < 0) {
    *error = "the CMA-ES state has the wrong shape (" + std::to_string(state.mean_size()) +
             " genes, lambda " + std::to_string(state.lambda()) + ", " +
             std::to_string(state.next_steps_size()) + " step values)";
    return false;
  }
  CmaEs cma(state.lambda(), Vector::Zero(), state.sigma());
  for (int i = 0; i < n; ++i) {
    cma.mean_(i) = state.mean(i);
    cma.path_c_(i) = state.path_c(i);
    cma.path_sigma_(i) = state.path_sigma(i);
    for (int j = 0; j < n; ++j) cma.c_(i, j) = state.covariance(i * n + j);
  }
  cma.updates_ = state.updates();
  cma.steps_.assign(static_cast<size_t>(state.lambda()), Vector::Zero());
  for (int k = 0; k < state.lambda(); ++k) {
    for (int i = 0; i < n; ++i) cma.steps_[static_cast<size_t>(k)](i) = state.next_steps(k * n + i);
  }
  cma.Decompose();
  *out = std::move(cma);
  return true;
}

}  // namespace forage::master
