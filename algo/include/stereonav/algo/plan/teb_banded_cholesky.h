// Cholesky factorisation and solve of a symmetric positive-definite banded matrix (the TEB normal
// equations: each cost couples at most three neighbouring poses, so the half-bandwidth is small).
// Storage is the lower band, row-major, sized once at init; factor() and solve() never allocate.
#pragma once

#include <cstddef>

#include "stereonav/algo/fixed/fixed_vector.h"

namespace stereonav::plan {

class BandedCholesky {
 public:
  BandedCholesky() = default;
  // Room for n x n matrices of half-bandwidth `bandwidth` (entries with |i - j| <= bandwidth).
  void reserve_at_init(std::size_t max_n, std::size_t bandwidth);

  // Starts an n x n matrix of zeros (n <= max_n).
  void clear(std::size_t n);
  // Copies another matrix of the same bandwidth (no allocation: both were sized at init).
  void assign(const BandedCholesky& o);
  std::size_t size() const { return n_; }
  std::size_t bandwidth() const { return b_; }

  // A(i, j) for j <= i <= j + bandwidth: the lower band only (the matrix is symmetric).
  double& lower(std::size_t i, std::size_t j) { return a_[i * (b_ + 1) + (i - j)]; }
  double lower(std::size_t i, std::size_t j) const { return a_[i * (b_ + 1) + (i - j)]; }

  // In place: A = L Lᵀ. False when A is not (numerically) positive definite; A is then spoilt.
  bool factor();
  // x = A⁻¹ b after factor(); b and x may alias. Both hold size() values.
  void solve(const double* b, double* x) const;

 private:
  FixedVector<double> a_;
  std::size_t n_ = 0;
  std::size_t b_ = 0;
};

}  // namespace stereonav::plan
