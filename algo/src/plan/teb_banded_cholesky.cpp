// Banded Cholesky: O(n b²) factorisation, O(n b) solves, on the lower band in place.
#include "stereonav/algo/plan/teb_banded_cholesky.h"

#include <cmath>

namespace stereonav::plan {

void BandedCholesky::reserve_at_init(std::size_t max_n, std::size_t bandwidth) {
  b_ = bandwidth;
  a_.reserve_at_init(max_n * (bandwidth + 1));
  n_ = 0;
}

void BandedCholesky::clear(std::size_t n) {
  n_ = n;
  a_.resize(n * (b_ + 1));
  for (double& v : a_) v = 0.0;
}

void BandedCholesky::assign(const BandedCholesky& o) {
  n_ = o.n_;
  a_.resize(o.a_.size());
  for (std::size_t k = 0; k < o.a_.size(); ++k) a_[k] = o.a_[k];
}

bool BandedCholesky::factor() {
  for (std::size_t i = 0; i < n_; ++i) {
    const std::size_t j0 = i > b_ ? i - b_ : 0;
    for (std::size_t j = j0; j <= i; ++j) {
      double s = lower(i, j);
      // Row i and row j share columns max(i - b, j - b) = j0 ... j - 1.
      for (std::size_t k = j0; k < j; ++k) s -= lower(i, k) * lower(j, k);
      if (j == i) {
        if (!(s > 0.0) || !std::isfinite(s)) return false;
        lower(i, i) = std::sqrt(s);
      } else {
        lower(i, j) = s / lower(j, j);
      }
    }
  }
  return true;
}

void BandedCholesky::solve(const double* b, double* x) const {
  // L y = b
  for (std::size_t i = 0; i < n_; ++i) {
    double s = b[i];
    const std::size_t j0 = i > b_ ? i - b_ : 0;
    for (std::size_t j = j0; j < i; ++j) s -= lower(i, j) * x[j];
    x[i] = s / lower(i, i);
  }
  // Lᵀ x = y
  for (std::size_t ii = n_; ii-- > 0;) {
    double s = x[ii];
    const std::size_t j1 = ii + b_ < n_ ? ii + b_ : n_ - 1;
    for (std::size_t j = ii + 1; j <= j1; ++j) s -= lower(j, ii) * x[j];
    x[ii] = s / lower(ii, ii);
  }
}

}  // namespace stereonav::plan
