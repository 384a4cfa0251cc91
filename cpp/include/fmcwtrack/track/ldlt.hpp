// FixedLdlt<N>: the L D L^T factorisation of a small fixed-size symmetric positive-definite
// matrix, and solves with it, for the Kalman update (innovation covariance S, 8x8 here).
//
// Unpivoted: S = L D L^T with L unit lower triangular and D diagonal. For a symmetric matrix the
// factorisation exists with every d_k > 0 exactly when S is positive-definite (the leading
// principal minors are d_1 ... d_k), so `factor` doubles as the SPD check: it fails unless every
// pivot is finite and > 0. Pivoting (as Eigen::LDLT does) only matters for indefinite matrices,
// which the filter rejects anyway; without it the loops have compile-time bounds, unroll fully
// and run an order of magnitude faster than Eigen's dynamic-blocked LDLT on an 8x8 (measured:
// tools/bench/bench_track.py, docs/track.md). No heap, no exceptions.
#pragma once

#include <Eigen/Dense>
#include <cmath>

namespace fmcwtrack {

template <int N>
class FixedLdlt {
 public:
  using Matrix = Eigen::Matrix<float, N, N>;
  using Vector = Eigen::Matrix<float, N, 1>;
  // Right-hand sides are solved in row-major storage: each step is an axpy on a whole row.
  template <int M>
  using Rhs = Eigen::Matrix<float, N, M, (M == 1 && N != 1) ? Eigen::ColMajor : Eigen::RowMajor>;

  // Factorises the symmetric matrix S (its lower triangle is read). Returns false, leaving the
  // object unusable, unless S is positive-definite with finite pivots.
  bool factor(const Matrix& S) noexcept {
    for (int j = 0; j < N; ++j) {
      float w[N > 0 ? N : 1];  // w_k = L(j, k) d_k
      float dj = S(j, j);
      for (int k = 0; k < j; ++k) {
        w[k] = L_(j, k) * d_(k);
        dj -= w[k] * L_(j, k);
      }
      if (!(dj > 0.0f) || !std::isfinite(dj)) return false;
      d_(j) = dj;
      inv_d_(j) = 1.0f / dj;
      for (int i = j + 1; i < N; ++i) {
        float s = S(i, j);
        for (int k = 0; k < j; ++k) s -= L_(i, k) * w[k];
        L_(i, j) = s * inv_d_(j);
      }
    }
    return true;
  }

  // B <- S^-1 B (forward substitution with L, scaling by D^-1, back substitution with L^T).
  template <int M>
  void solve_in_place(Rhs<M>* B) const noexcept {
    for (int i = 1; i < N; ++i)
      for (int k = 0; k < i; ++k) B->row(i) -= L_(i, k) * B->row(k);
    for (int i = 0; i < N; ++i) B->row(i) *= inv_d_(i);
    for (int i = N - 2; i >= 0; --i)
      for (int k = i + 1; k < N; ++k) B->row(i) -= L_(k, i) * B->row(k);
  }

  const Vector& d() const noexcept { return d_; }

 private:
  Matrix L_ = Matrix::Identity();
  Vector d_ = Vector::Zero();
  Vector inv_d_ = Vector::Zero();
};

}  // namespace fmcwtrack
