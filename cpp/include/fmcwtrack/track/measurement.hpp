// The measurement z a matched cluster gives the Kalman filter (Algorithm 2 step 5, eqs. 8-10).
//
// z = [Px, Py, Vx, Vy, BXmax, BXmin, BYmax, BYmin], H = I. The box edges come from the same plots
// as the centroid, so their noise is the centroid's plus their own: R gives each edge the
// variance sigma_pos^2 + sigma_box^2 and the covariance sigma_pos^2 with its axis's centroid and
// other edge. This is exactly measuring the edges as offsets from the centroid with independent
// noise sigma_box (H with -1 at (edge, centroid)), written so that H = I. Treating the edges as
// independent absolute measurements instead would count the centroid's jitter five times over
// and make the velocity jittery. The velocity combines the
// cluster's radial velocity Vr with a tangential speed from the centroid's angular displacement
// since the track's previous matched centroid (eq. 8), damped by xi (eqs. 9-10).
//
// Signs. Azimuth phi is measured from +y toward +x, so the line-of-sight unit vector is
// u_r = (sin phi, cos phi) and the unit vector of increasing azimuth is u_t = (cos phi, -sin phi).
// With theta = phi_k - phi_{k-1}, V_t = r_{k-1} sin(theta) / dt (eq. 8) and
//   Vx = Vr sin phi + xi V_t cos phi                                     (eq. 9)
//   Vy = Vr cos phi - xi V_t sin phi                                     (eq. 10, our signs)
// The paper's eq. (10) has "+": with its angle convention the tangential axis points the other
// way; ours is the one for which V = Vr u_r + V_t u_t is the velocity.
//
// Noise. R has sigma_pos^2 on the position, the edge terms above, and on the velocity sigma_vr^2
// along u_r plus sigma_t^2 along u_t, where
//   sigma_t^2 = (xi * sqrt(2) * sigma_pos / dt)^2 + ((1 - xi) * sigma_tangential_prior)^2:
// the first term is the differenced centroid noise, the second the tangential speed that xi < 1
// deliberately leaves out of the measurement (an unknown of typical size sigma_tangential_prior).
//
// Cross-range noise (azimuth_sigma_rad > 0; 0 = off, the isotropic model above exactly). An
// azimuth error moves the whole cluster sideways by about r * sigma_az, along u_t: the centroid
// and all four edges together. R then adds (r sigma_az)^2 u_t u_t^T to the common 2-D
// displacement of the position-like entries (centroid and edges: x-like entries share the xx
// term, y-like the yy term, every x-y pair the xy term), and the differenced-centroid term of
// sigma_t uses sqrt(sigma_pos^2 + (r sigma_az)^2) in place of sigma_pos. So far targets, whose
// cross-range position is noisier, move the filter (and its velocity) less per frame.
#pragma once

#include "fmcwtrack/cluster/features.hpp"
#include "fmcwtrack/track/motion_model.hpp"

namespace fmcwtrack {

struct MeasurementNoise {
  float pos_sigma_m = 0.25f;
  float vr_sigma_mps = 0.25f;
  float box_sigma_m = 0.4f;
  float tangential_prior_sigma_mps = 3.0f;
  float xi = 1.0f;
  float azimuth_sigma_rad = 0.0f;  // cross-range noise r * sigma_az along u_t (0 = off)
};

// The centroid a track was last matched to (eq. 8's r_{k-1}, phi_{k-1}).
struct PreviousCentroid {
  float range_m = 0.0f;
  float azimuth_rad = 0.0f;
  double time_s = 0.0;
};

// Eq. (8): tangential speed (m/s, positive toward increasing azimuth).
float tangential_speed(const PreviousCentroid& prev, float azimuth_rad, double time_s) noexcept;

// Builds z and R from cluster `c` observed at `time_s`.
void cluster_measurement(const ClusterFeatures& c, const PreviousCentroid& prev, double time_s,
                         const MeasurementNoise& noise, TrackState* z, TrackCov* R) noexcept;

// The velocity covariance sigma_r^2 u_r u_r^T + sigma_t^2 u_t u_t^T at azimuth phi (2x2, row-major
// xx, xy, yy).
void polar_velocity_covariance(float azimuth_rad, float sigma_r, float sigma_t, float* cxx,
                               float* cxy, float* cyy) noexcept;

}  // namespace fmcwtrack
