// A small C++ cube synthesizer for the whole-chain tests, following the reference signal model of
// fmcwtrack.sim.adc.synthesize_cube: for each point scatterer (range r, radial velocity
// v, azimuth az, complex amplitude a), chirp m (TDM slot t = m % num_tx), receiver n, sample s:
//   x = a exp(j 2 pi (S 2 r / c / fs) s) exp(j (4 pi f0 / c)(r + v m Tc))
//         exp(j pi sign sin(az) (t num_rx + n))
// summed over scatterers in double and rounded to complex<float>, plus optional complex Gaussian
// noise from a seeded generator (its own xorshift + Box-Muller, so the cube is the same on every
// platform and standard library). Test code only.
#pragma once

#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fmcwtrack/config/radar_config.hpp"
#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack::test {

struct Scatterer {
  double range_m = 10.0;
  double velocity_mps = 0.0;
  double azimuth_rad = 0.0;
  double amplitude = 1.0;
};

class NoiseSource {
 public:
  explicit NoiseSource(std::uint64_t seed) : state_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  double uniform() {  // (0, 1)
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    return (static_cast<double>(state_ >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  // A pair of independent N(0, 1) values.
  void gaussian_pair(double* a, double* b) {
    const double u1 = uniform();
    const double u2 = uniform();
    const double rad = std::sqrt(-2.0 * std::log(u1));
    *a = rad * std::cos(2.0 * kPi * u2);
    *b = rad * std::sin(2.0 * kPi * u2);
  }

 private:
  std::uint64_t state_;
};

// Fills `cube` (resized to chirps * rx * samples) in (chirp, rx, sample) order.
inline void synthesize_cube(const RadarConfig& cfg, const std::vector<Scatterer>& scatterers,
                            double noise_std, std::uint64_t seed,
                            std::vector<std::complex<float>>* cube) {
  const int ns = cfg.samples_per_chirp, nrx = cfg.num_rx, ntx = cfg.num_tx;
  const int nm = cfg.chirps_per_frame();
  const std::size_t total =
      static_cast<std::size_t>(nm) * static_cast<std::size_t>(nrx) * static_cast<std::size_t>(ns);
  std::vector<std::complex<double>> acc(total, {0.0, 0.0});
  std::vector<std::complex<double>> fast(static_cast<std::size_t>(ns));
  const double sign = cfg.azimuth_sign < 0 ? -1.0 : 1.0;
  const double tc = cfg.chirp_period_s();
  for (const Scatterer& sc : scatterers) {
    const double beat = cfg.slope_hz_per_s * 2.0 * sc.range_m / kSpeedOfLight / cfg.sample_rate_hz;
    for (int s = 0; s < ns; ++s)
      fast[static_cast<std::size_t>(s)] = std::polar(1.0, 2.0 * kPi * beat * s);
    const double k = 4.0 * kPi * cfg.start_freq_hz / kSpeedOfLight;
    for (int m = 0; m < nm; ++m) {
      const int t = m % ntx;
      const std::complex<double> slow =
          sc.amplitude * std::polar(1.0, k * (sc.range_m + sc.velocity_mps * m * tc));
      for (int n = 0; n < nrx; ++n) {
        const std::complex<double> f =
            slow * std::polar(1.0, kPi * sign * std::sin(sc.azimuth_rad) * (t * nrx + n));
        std::complex<double>* row =
            &acc[(static_cast<std::size_t>(m) * static_cast<std::size_t>(nrx) +
                  static_cast<std::size_t>(n)) *
                 static_cast<std::size_t>(ns)];
        for (int s = 0; s < ns; ++s) row[s] += f * fast[static_cast<std::size_t>(s)];
      }
    }
  }
  cube->resize(total);
  NoiseSource noise(seed);
  const double scale = noise_std / std::sqrt(2.0);
  for (std::size_t i = 0; i < total; ++i) {
    double re = acc[i].real(), im = acc[i].imag();
    if (noise_std > 0.0) {
      double a = 0.0, b = 0.0;
      noise.gaussian_pair(&a, &b);
      re += scale * a;
      im += scale * b;
    }
    (*cube)[i] = std::complex<float>(static_cast<float>(re), static_cast<float>(im));
  }
}

// A small radar for whole-chain tests: 128 samples (0.24 m bins, 31 m), 2 TX x 32 loops
// (0.55 m/s bins, +-8.9 m/s), 4 RX; 32,768 complex samples per frame.
inline RadarConfig small_radar() {
  RadarConfig r;
  r.samples_per_chirp = 128;
  r.loops_per_frame = 32;
  return r;
}

}  // namespace fmcwtrack::test
