// KalmanFilter<StateSize, MeasSize>: a fixed-size linear Kalman filter (Algorithm 2, steps 1-2
// and 7-10), written as x' = A x (the paper writes x A).
//
// The update is the careful one: it checks that every input is finite, solves with the innovation
// covariance by an L D L^T factorisation (FixedLdlt, ldlt.hpp: fixed-size, unpivoted, which is
// also the positive-definiteness check; never an explicit inverse), updates P in the Joseph form
// (I - K H) P (I - K H)^T + K R K^T, re-symmetrises P, and commits nothing on failure, so a bad
// measurement leaves the filter exactly as it was. Fixed-size Eigen types only: no heap.
#pragma once

#include <Eigen/Dense>

#include "fmcwtrack/core/status.hpp"
#include "fmcwtrack/track/ldlt.hpp"

namespace fmcwtrack {

template <int StateSize, int MeasSize>
class KalmanFilter {
 public:
  using State = Eigen::Matrix<float, StateSize, 1>;
  using StateCov = Eigen::Matrix<float, StateSize, StateSize>;
  using Meas = Eigen::Matrix<float, MeasSize, 1>;
  using MeasCov = Eigen::Matrix<float, MeasSize, MeasSize>;
  using MeasMatrix = Eigen::Matrix<float, MeasSize, StateSize>;
  using Gain = Eigen::Matrix<float, StateSize, MeasSize>;

  KalmanFilter() noexcept : x_(State::Zero()), P_(StateCov::Identity()) {}

  // Sets the state; P must be finite, symmetric (it is re-symmetrised) and positive-definite.
  Status init(const State& x, const StateCov& P) noexcept {
    if (!x.allFinite() || !P.allFinite())
      return Status(StatusCode::kNumericalError, "state", "non-finite initial state");
    const StateCov Ps = symmetrised(P);
    FixedLdlt<StateSize> ldlt;
    if (!ldlt.factor(Ps))
      return Status(StatusCode::kNumericalError, "covariance", "not positive-definite");
    x_ = x;
    P_ = Ps;
    return Status::ok();
  }

  // Steps 1-2: x = A x, P = A P A^T + Q.
  Status predict(const StateCov& A, const StateCov& Q) noexcept {
    if (!A.allFinite() || !Q.allFinite())
      return Status(StatusCode::kNumericalError, "transition", "non-finite A or Q");
    const State x = A * x_;
    const StateCov P = symmetrised(A * P_ * A.transpose() + Q);
    if (!x.allFinite() || !P.allFinite() || !(P.diagonal().array() > 0.0f).all())
      return Status(StatusCode::kNumericalError, "predict", "non-finite or degenerate result");
    x_ = x;
    P_ = P;
    return Status::ok();
  }

  // Steps 1-2 with a structured transition: `transition(&x, &P)` must set x = A x and
  // P = A P A^T (for sparse A this is much cheaper than the dense products); then P += Q.
  template <typename Transition>
  Status predict_with(Transition&& transition, const StateCov& Q) noexcept {
    State x = x_;
    StateCov P = P_;
    transition(&x, &P);
    P = symmetrised(P + Q);
    if (!x.allFinite() || !P.allFinite() || !(P.diagonal().array() > 0.0f).all())
      return Status(StatusCode::kNumericalError, "predict", "non-finite or degenerate result");
    x_ = x;
    P_ = P;
    return Status::ok();
  }

  // Innovation covariance S = H P H^T + R (for gating).
  MeasCov innovation_covariance(const MeasMatrix& H, const MeasCov& R) const noexcept {
    return symmetrised(H * P_ * H.transpose() + R);
  }

  // Steps 7-10. On any failure the state and covariance are left untouched.
  Status update(const Meas& z, const MeasMatrix& H, const MeasCov& R) noexcept {
    if (!z.allFinite() || !H.allFinite() || !R.allFinite())
      return Status(StatusCode::kNumericalError, "measurement", "non-finite z, H or R");
    const Meas y = z - H * x_;
    const MeasCov S = innovation_covariance(H, R);
    FixedLdlt<MeasSize> ldlt;
    if (!ldlt.factor(S))
      return Status(StatusCode::kNumericalError, "innovation", "S not positive-definite");
    // K = P H^T S^-1, computed as (S^-1 H P)^T since S and P are symmetric.
    typename FixedLdlt<MeasSize>::template Rhs<StateSize> X = H * P_;
    ldlt.solve_in_place(&X);
    const Gain K = X.transpose();
    const State x = x_ + K * y;
    const StateCov I_KH = StateCov::Identity() - K * H;
    const StateCov P = joseph(I_KH, K, R);
    if (!x.allFinite() || !P.allFinite() || !(P.diagonal().array() > 0.0f).all())
      return Status(StatusCode::kNumericalError, "update", "non-finite or degenerate result");
    x_ = x;
    P_ = P;
    return Status::ok();
  }

  // Steps 7-10 for H = I (MeasSize == StateSize), with the same checks: the Joseph form reduces
  // to (I - K) P (I - K)^T + K R K^T (joseph_identity), and K = P S^-1 = (S^-1 P)^T.
  Status update_identity(const Meas& z, const MeasCov& R) noexcept {
    static_assert(MeasSize == StateSize, "update_identity needs H = I");
    if (!z.allFinite() || !R.allFinite())
      return Status(StatusCode::kNumericalError, "measurement", "non-finite z or R");
    const Meas y = z - x_;
    const MeasCov S = symmetrised(P_ + R);
    FixedLdlt<MeasSize> ldlt;
    if (!ldlt.factor(S))
      return Status(StatusCode::kNumericalError, "innovation", "S not positive-definite");
    // P is symmetric, so its column-major storage read row-major is P itself (a plain copy, no
    // transposition), and X = S^-1 P stored row-major read column-major is X^T = K.
    using Rhs = typename FixedLdlt<MeasSize>::template Rhs<StateSize>;
    Rhs X = Eigen::Map<const Rhs>(P_.data());
    ldlt.solve_in_place(&X);
    const Gain K = Eigen::Map<const Gain>(X.data());
    const State x = x_ + K * y;
    const StateCov P = joseph_identity(K, R);
    if (!x.allFinite() || !P.allFinite() || !(P.diagonal().array() > 0.0f).all())
      return Status(StatusCode::kNumericalError, "update", "non-finite or degenerate result");
    x_ = x;
    P_ = P;
    return Status::ok();
  }

  const State& state() const noexcept { return x_; }
  const StateCov& covariance() const noexcept { return P_; }

  static bool is_positive_definite(const StateCov& P) noexcept {
    const Eigen::LLT<StateCov> llt(P);
    return llt.info() == Eigen::Success;
  }

 private:
  template <typename Derived>
  static typename Derived::PlainObject symmetrised(const Eigen::MatrixBase<Derived>& m) noexcept {
    const typename Derived::PlainObject p = m;
    return 0.5f * (p + p.transpose());
  }

  // Joseph form (I - K H) P (I - K H)^T + K R K^T, symmetrised (valid for any gain K). The
  // products are lazy (coefficient-based) products of fixed-size matrices.
  StateCov joseph(const StateCov& I_KH, const Gain& K, const MeasCov& R) const noexcept {
    const StateCov A = I_KH.lazyProduct(P_);
    const Gain B = K.lazyProduct(R);
    const StateCov P = A.lazyProduct(I_KH.transpose()) + B.lazyProduct(K.transpose());
    return symmetrised(P);
  }

  // The same Joseph form for H = I, with three 8x8 products instead of four: with
  // A = (I - K) P, (I - K) P (I - K)^T + K R K^T = A - A K^T + K R K^T = A + (K R - A) K^T
  // exactly, for any K.
  StateCov joseph_identity(const Gain& K, const MeasCov& R) const noexcept {
    const StateCov A = P_ - K.lazyProduct(P_);
    const StateCov D = K.lazyProduct(R) - A;
    const StateCov P = A + D.lazyProduct(K.transpose());
    return symmetrised(P);
  }

  State x_;
  StateCov P_;
};

}  // namespace fmcwtrack
