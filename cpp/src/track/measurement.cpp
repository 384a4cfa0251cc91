#include "fmcwtrack/track/measurement.hpp"

#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

using namespace state_index;

namespace {
float wrap_pi(float a) noexcept {
  const float two_pi = static_cast<float>(2.0 * kPi);
  while (a > static_cast<float>(kPi)) a -= two_pi;
  while (a < -static_cast<float>(kPi)) a += two_pi;
  return a;
}
}  // namespace

float tangential_speed(const PreviousCentroid& prev, float azimuth_rad, double time_s) noexcept {
  const double dt = time_s - prev.time_s;
  if (!(dt > 0.0)) return 0.0f;
  const float theta = wrap_pi(azimuth_rad - prev.azimuth_rad);
  return static_cast<float>(static_cast<double>(prev.range_m * std::sin(theta)) / dt);  // eq. (8)
}

void polar_velocity_covariance(float azimuth_rad, float sigma_r, float sigma_t, float* cxx,
                               float* cxy, float* cyy) noexcept {
  const float s = std::sin(azimuth_rad), c = std::cos(azimuth_rad);
  const float vr = sigma_r * sigma_r, vt = sigma_t * sigma_t;
  // u_r = (s, c), u_t = (c, -s).
  *cxx = vr * s * s + vt * c * c;
  *cxy = vr * s * c - vt * c * s;
  *cyy = vr * c * c + vt * s * s;
}

void cluster_measurement(const ClusterFeatures& c, const PreviousCentroid& prev, double time_s,
                         const MeasurementNoise& noise, TrackState* z, TrackCov* R) noexcept {
  const float phi = c.azimuth_rad;
  const float vt = tangential_speed(prev, phi, time_s);
  const float xi = noise.xi;
  const float s = std::sin(phi), co = std::cos(phi);
  (*z)(kPx) = c.px_m;
  (*z)(kPy) = c.py_m;
  (*z)(kVx) = c.vr_mps * s + xi * vt * co;  // eq. (9)
  (*z)(kVy) = c.vr_mps * co - xi * vt * s;  // eq. (10), our signs
  (*z)(kBxMax) = c.bx_max_m;
  (*z)(kBxMin) = c.bx_min_m;
  (*z)(kByMax) = c.by_max_m;
  (*z)(kByMin) = c.by_min_m;

  const double dt = time_s - prev.time_s;
  const float dtf = dt > 1e-6 ? static_cast<float>(dt) : 1e-6f;
  const float cross = noise.azimuth_sigma_rad * c.range_m;  // cross-range sigma, m
  const float vp = noise.pos_sigma_m * noise.pos_sigma_m;
  const float sigma_pos_t = cross > 0.0f ? std::sqrt(vp + cross * cross) : noise.pos_sigma_m;
  const float geom = xi * std::sqrt(2.0f) * sigma_pos_t / dtf;
  const float unk = (1.0f - xi) * noise.tangential_prior_sigma_mps;
  const float sigma_t = std::sqrt(geom * geom + unk * unk);
  R->setZero();
  const float vb = noise.box_sigma_m * noise.box_sigma_m;
  (*R)(kPx, kPx) = vp;
  (*R)(kPy, kPy) = vp;
  float cxx, cxy, cyy;
  polar_velocity_covariance(phi, noise.vr_sigma_mps, sigma_t, &cxx, &cxy, &cyy);
  (*R)(kVx, kVx) = cxx;
  (*R)(kVx, kVy) = cxy;
  (*R)(kVy, kVx) = cxy;
  (*R)(kVy, kVy) = cyy;
  // Edges share the centroid's noise (see the header).
  const int groups[2][3] = {{kPx, kBxMax, kBxMin}, {kPy, kByMax, kByMin}};
  for (const auto& g : groups) {
    for (int i : g)
      for (int j : g) (*R)(i, j) = vp;
    (*R)(g[1], g[1]) += vb;
    (*R)(g[2], g[2]) += vb;
  }
  if (cross > 0.0f) {
    // Common sideways displacement of the centroid and edges: (r sigma_az)^2 u_t u_t^T.
    const float vc = cross * cross;
    const float txx = vc * co * co, txy = -vc * co * s, tyy = vc * s * s;  // u_t = (co, -s)
    for (int i : groups[0]) {
      for (int j : groups[0]) (*R)(i, j) += txx;
      for (int j : groups[1]) {
        (*R)(i, j) += txy;
        (*R)(j, i) += txy;
      }
    }
    for (int i : groups[1])
      for (int j : groups[1]) (*R)(i, j) += tyy;
  }
}

}  // namespace fmcwtrack
