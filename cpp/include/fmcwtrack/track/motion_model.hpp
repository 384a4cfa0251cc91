// The tracker's state and its motion model: constant velocity, box edges moving with the centroid.
//
// x = [Px, Py, Vx, Vy, BXmax, BXmin, BYmax, BYmin] (Algorithm 2), radar frame, metres and m/s.
// Over dt:  P += V dt, and every box edge moves with the centroid: BX += Vx dt, BY += Vy dt.
// Process noise: continuous white acceleration of spectral density q_a (m^2/s^3) on each axis,
// which moves the centroid and the edges of that axis together (so they stay correlated), plus
// an independent random walk of density q_s (m^2/s) on each edge for shape change.
#pragma once

#include <Eigen/Dense>

namespace fmcwtrack {

namespace state_index {
enum : int { kPx = 0, kPy, kVx, kVy, kBxMax, kBxMin, kByMax, kByMin, kSize };
}  // namespace state_index

using TrackState = Eigen::Matrix<float, state_index::kSize, 1>;
using TrackCov = Eigen::Matrix<float, state_index::kSize, state_index::kSize>;

// A(dt), the transition matrix, so that x(t+dt) = A x(t).
TrackCov cv_transition(float dt_s) noexcept;

// x = A(dt) x and P = A(dt) P A(dt)^T in place, by row and column operations (A = I + dt E is
// sparse: 96 multiply-adds instead of two dense 8x8 products).
void cv_apply(float dt_s, TrackState* x, TrackCov* P) noexcept;

// Q(dt) for accel_psd q_a (m^2/s^3) and shape_psd q_s (m^2/s).
TrackCov cv_process_noise(float dt_s, float accel_psd, float shape_psd) noexcept;

}  // namespace fmcwtrack
