#include "mstep/nnls.h"

#include <algorithm>
#include <cmath>

namespace mstep {
namespace {

// A Cholesky pivot d_j is accepted only if d_j > kPivotTolerance * H_jj. The
// rounding error of d_j is about 2 * n * eps * H_jj (~1.4e-14 at n = 32), so
// this rejects numerically dependent columns while a ridge of 1e-8 relative
// keeps every genuine pivot five orders of magnitude above the threshold.
constexpr double kPivotTolerance = 1e-13;

}  // namespace

NnlsSolver::NnlsSolver(int max_size, NnlsOptions options)
    : max_size_(std::max(max_size, 0)),
      options_(options),
      factor_(max_size_, max_size_),
      z_(max_size_),
      w_(max_size_),
      passive_(max_size_, 0),
      is_passive_(max_size_, 0),
      is_excluded_(max_size_, 0) {
  factor_.setZero();
  z_.setZero();
  w_.setZero();
}

NnlsStatus NnlsSolver::Solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                             const Eigen::Ref<const Eigen::VectorXd>& g,
                             Eigen::Ref<Eigen::VectorXd> x, bool warm_start) {
  NnlsStatus status;
  const int n = static_cast<int>(g.size());
  if (n > max_size_ || H.rows() != n || H.cols() != n || x.size() != n) {
    x.setZero();
    return status;
  }

  if (n > 0 && !(H.allFinite() && g.allFinite())) {
    x.setZero();
    return status;
  }
  const double h_max = n > 0 ? H.cwiseAbs().maxCoeff() : 0.0;
  const double g_max = n > 0 ? g.cwiseAbs().maxCoeff() : 0.0;

  ClearPassive(n);
  if (warm_start) {
    bool x_finite = true;
    for (int i = 0; i < n; ++i) x_finite = x_finite && std::isfinite(x(i));
    if (!x_finite) x.setZero();
    for (int i = 0; i < n; ++i) {
      if (x(i) > 0.0) {
        passive_[num_passive_++] = i;
        is_passive_[i] = 1;
      } else {
        x(i) = 0.0;
      }
    }
    if (num_passive_ > 0 && InnerLoop(H, g, x, false) == InnerResult::kFactorFailed) {
      ClearPassive(n);
      x.setZero();
    }
  } else {
    x.setZero();
  }

  int num_excluded = 0;
  while (true) {
    double x_max = 0.0;
    w_.head(n) = -g;
    for (int k = 0; k < num_passive_; ++k) {
      const int j = passive_[k];
      w_.head(n) -= H.col(j) * x(j);
      x_max = std::max(x_max, x(j));
    }
    const double threshold = options_.tolerance * std::max(g_max, h_max * x_max);

    int candidate = -1;
    double best = threshold;
    bool excluded_violates = false;
    for (int i = 0; i < n; ++i) {
      if (is_passive_[i] || !(w_(i) > threshold)) continue;
      if (is_excluded_[i]) {
        excluded_violates = true;
      } else if (w_(i) > best) {
        best = w_(i);
        candidate = i;
      }
    }
    if (candidate < 0) {
      status.converged = !excluded_violates;
      return status;
    }
    if (status.iterations >= options_.max_iterations) return status;
    ++status.iterations;

    passive_[num_passive_++] = candidate;
    is_passive_[candidate] = 1;
    const InnerResult result = InnerLoop(H, g, x, true);
    if (result == InnerResult::kFactorFailed) return status;
    if (result == InnerResult::kRejected) {
      is_excluded_[candidate] = 1;
      ++num_excluded;
    } else if (num_excluded > 0) {
      std::fill(is_excluded_.begin(), is_excluded_.begin() + n, 0);
      num_excluded = 0;
    }
  }
}

NnlsSolver::InnerResult NnlsSolver::InnerLoop(const Eigen::Ref<const Eigen::MatrixXd>& H,
                                              const Eigen::Ref<const Eigen::VectorXd>& g,
                                              Eigen::Ref<Eigen::VectorXd> x, bool check_added) {
  while (true) {
    if (!ExtendFactor(H)) return InnerResult::kFactorFailed;
    SolvePassive(g);

    // The newly added index must enter with a positive value; with rounding
    // it may not, and keeping it would stall the method, so reject it.
    if (check_added && !(z_(num_passive_ - 1) > 0.0)) {
      --num_passive_;
      is_passive_[passive_[num_passive_]] = 0;
      num_factored_ = std::min(num_factored_, num_passive_);
      return InnerResult::kRejected;
    }
    check_added = false;

    double alpha = 1.0;
    int blocking = -1;
    for (int k = 0; k < num_passive_; ++k) {
      if (z_(k) > 0.0) continue;
      const double xk = x(passive_[k]);
      const double ratio = xk / (xk - z_(k));
      if (blocking < 0 || ratio < alpha) {
        alpha = ratio;
        blocking = k;
      }
    }
    if (blocking < 0) {
      for (int k = 0; k < num_passive_; ++k) x(passive_[k]) = z_(k);
      return InnerResult::kOk;
    }
    for (int k = 0; k < num_passive_; ++k) {
      const int i = passive_[k];
      x(i) += alpha * (z_(k) - x(i));
    }
    x(passive_[blocking]) = 0.0;
    DropNonPositive(x);
  }
}

bool NnlsSolver::ExtendFactor(const Eigen::Ref<const Eigen::MatrixXd>& H) {
  for (int j = num_factored_; j < num_passive_; ++j) {
    const int pj = passive_[j];
    // Columns of factor_ are contiguous: the inner products vectorise.
    auto fj = factor_.col(j);
    for (int k = 0; k < j; ++k) {
      const double s = H(passive_[k], pj) - factor_.col(k).head(k).dot(fj.head(k));
      fj(k) = s / factor_(k, k);
    }
    const double d = H(pj, pj) - fj.head(j).squaredNorm();
    if (!(d > kPivotTolerance * std::abs(H(pj, pj)))) return false;
    factor_(j, j) = std::sqrt(d);
    num_factored_ = j + 1;
  }
  return true;
}

void NnlsSolver::SolvePassive(const Eigen::Ref<const Eigen::VectorXd>& g) {
  const int p = num_passive_;
  for (int j = 0; j < p; ++j) {
    const double s = -g(passive_[j]) - factor_.col(j).head(j).dot(z_.head(j));
    z_(j) = s / factor_(j, j);
  }
  for (int j = p - 1; j >= 0; --j) {
    z_(j) /= factor_(j, j);
    const double zj = z_(j);
    for (int m = 0; m < j; ++m) z_(m) -= factor_(m, j) * zj;
  }
}

void NnlsSolver::DropNonPositive(Eigen::Ref<Eigen::VectorXd> x) {
  int kept = 0;
  for (int k = 0; k < num_passive_; ++k) {
    const int i = passive_[k];
    if (x(i) > 0.0) {
      passive_[kept++] = i;
    } else {
      x(i) = 0.0;
      is_passive_[i] = 0;
      num_factored_ = std::min(num_factored_, k);
    }
  }
  num_passive_ = kept;
  num_factored_ = std::min(num_factored_, num_passive_);
}

void NnlsSolver::ClearPassive(int n) {
  std::fill(is_passive_.begin(), is_passive_.begin() + n, 0);
  std::fill(is_excluded_.begin(), is_excluded_.begin() + n, 0);
  num_passive_ = 0;
  num_factored_ = 0;
}

}  // namespace mstep
