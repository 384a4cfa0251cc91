#include "fmcwtrack/track/motion_model.hpp"

namespace fmcwtrack {

using namespace state_index;

TrackCov cv_transition(float dt_s) noexcept {
  TrackCov A = TrackCov::Identity();
  A(kPx, kVx) = dt_s;
  A(kPy, kVy) = dt_s;
  A(kBxMax, kVx) = dt_s;
  A(kBxMin, kVx) = dt_s;
  A(kByMax, kVy) = dt_s;
  A(kByMin, kVy) = dt_s;
  return A;
}

void cv_apply(float dt_s, TrackState* x, TrackCov* P) noexcept {
  // Rows moved by each velocity: every position-like entry of that axis.
  const int rows_x[3] = {kPx, kBxMax, kBxMin};
  const int rows_y[3] = {kPy, kByMax, kByMin};
  for (int i : rows_x) (*x)(i) += dt_s * (*x)(kVx);
  for (int i : rows_y) (*x)(i) += dt_s * (*x)(kVy);
  // P <- A P: add dt * (velocity row) to each moved row; then P <- P A^T on the columns.
  for (int i : rows_x) P->row(i) += dt_s * P->row(kVx);
  for (int i : rows_y) P->row(i) += dt_s * P->row(kVy);
  for (int j : rows_x) P->col(j) += dt_s * P->col(kVx);
  for (int j : rows_y) P->col(j) += dt_s * P->col(kVy);
}

TrackCov cv_process_noise(float dt_s, float accel_psd, float shape_psd) noexcept {
  const float dt2 = dt_s * dt_s;
  const float qpp = accel_psd * dt2 * dt_s / 3.0f;  // position-position
  const float qpv = accel_psd * dt2 / 2.0f;         // position-velocity
  const float qvv = accel_psd * dt_s;               // velocity-velocity
  TrackCov Q = TrackCov::Zero();
  // Per axis, the centroid and that axis's two edges share one displacement noise.
  const int pos[2] = {kPx, kPy};
  const int vel[2] = {kVx, kVy};
  const int edges[2][2] = {{kBxMax, kBxMin}, {kByMax, kByMin}};
  for (int a = 0; a < 2; ++a) {
    const int group[3] = {pos[a], edges[a][0], edges[a][1]};
    for (int i : group) {
      for (int j : group) Q(i, j) = qpp;
      Q(i, vel[a]) = qpv;
      Q(vel[a], i) = qpv;
    }
    Q(vel[a], vel[a]) = qvv;
    Q(edges[a][0], edges[a][0]) += shape_psd * dt_s;
    Q(edges[a][1], edges[a][1]) += shape_psd * dt_s;
  }
  return Q;
}

}  // namespace fmcwtrack
