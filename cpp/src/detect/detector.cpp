#include "fmcwtrack/detect/detector.hpp"

#include <algorithm>
#include <cmath>

#include "fmcwtrack/core/units_and_frames.hpp"

namespace fmcwtrack {

Status validate_detector_params(const DetectorParams& p, const RadarConfig& radar) {
  FMCWTRACK_RETURN_IF_ERROR(
      validate_cfar_params(p.cfar, radar.samples_per_chirp, radar.loops_per_frame));
  FMCWTRACK_RETURN_IF_ERROR(
      validate_pooling_params(p.pooling, radar.samples_per_chirp, radar.loops_per_frame));
  if (!(p.min_range_m >= 0.0) || !std::isfinite(p.min_range_m))
    return Status::invalid("min_range_m", "must be >= 0");
  if (!(p.max_range_m >= 0.0) || !std::isfinite(p.max_range_m))
    return Status::invalid("max_range_m", "must be >= 0 (0 = no limit)");
  if (p.angle.capon_doppler_span < 0 || 2 * p.angle.capon_doppler_span + 1 > radar.loops_per_frame)
    return Status::invalid("capon_doppler_span", "must be in [0, (loops_per_frame - 1) / 2]");
  if (!(p.min_snr_db >= 0.0) || !(p.min_snr_db <= 100.0))
    return Status::invalid("min_snr_db", "must be in [0, 100] dB");
  FMCWTRACK_RETURN_IF_ERROR(validate_peak_selection_params(p.peak, radar.samples_per_chirp));
  FMCWTRACK_RETURN_IF_ERROR(
      validate_range_dc_params(p.range_doppler.range_dc, radar.samples_per_chirp));
  if (p.max_range_m > 0.0 && p.max_range_m <= p.min_range_m)
    return Status::invalid("max_range_m", "must be larger than min_range_m");
  return Status::ok();
}

Status Detector::configure(const RadarConfig& radar, const DetectorParams& params,
                           const DetectorCapacity& capacity) {
  configured_ = false;
  FMCWTRACK_RETURN_IF_ERROR(radar.validate());
  if (radar.num_tx * radar.num_rx > kMaxElements)
    return Status::invalid("num_rx", "at most 16 virtual elements");
  FMCWTRACK_RETURN_IF_ERROR(validate_detector_params(params, radar));
  if (capacity.max_peaks < 1) return Status::invalid("max_peaks", "must be >= 1");
  if (capacity.max_detections < 1) return Status::invalid("max_detections", "must be >= 1");
  FMCWTRACK_RETURN_IF_ERROR(rd_.configure(radar, params.range_doppler));
  const RangeDopplerShape& s = rd_.shape();
  FMCWTRACK_RETURN_IF_ERROR(cfar_.configure(s.samples, s.loops, s.elements, params.cfar));
  FMCWTRACK_RETURN_IF_ERROR(fmcwtrack::virtual_array(radar, &va_));
  FMCWTRACK_RETURN_IF_ERROR(configure_array(radar, params.angle));
  radar_ = radar;
  params_ = params;
  capacity_ = capacity;
  hit_.assign(s.map_size(), 0);
  noise_.assign(s.map_size(), 0.0f);
  hit_index_.assign(s.map_size(), 0u);
  peaks_.clear();
  peaks_.reserve(capacity.max_peaks);
  FMCWTRACK_RETURN_IF_ERROR(select_.configure(s.samples, s.loops, rd_.range_window(),
                                              rd_.doppler_window(), params.peak,
                                              capacity.max_peaks));
  cand_.assign(capacity.max_peaks, PeakSelection::Candidate{});
  keep_.assign(capacity.max_peaks, 0);
  {
    const int P = params.angle.angle_bins;
    const std::vector<float> ones(static_cast<std::size_t>(s.elements), 1.0f);
    env_a_.assign(static_cast<std::size_t>(P / 2) + 1, 1.0f);
    if (params.peak.peak_selection == PeakSelectionMode::kSidelobe && s.elements > 1)
      window_envelope(ones.data(), s.elements, P, env_a_.data());
  }
  const auto V = static_cast<std::size_t>(s.elements);
  cov_.assign(static_cast<std::size_t>(s.samples) * V * V, cfloat());
  cov_ready_.assign(static_cast<std::size_t>(s.samples), 0);
  range_res_ = radar.range_resolution_m();
  vel_res_ = radar.velocity_resolution_m_per_s();
  min_bin_ = static_cast<int>(std::ceil(params.min_range_m / range_res_ - 1e-9));
  max_bin_ =
      params.max_range_m > 0.0
          ? std::min(s.samples - 1, static_cast<int>(std::floor(params.max_range_m / range_res_)))
          : s.samples - 1;
  min_snr_ratio_ =
      params.min_snr_db > 0.0 ? static_cast<float>(std::pow(10.0, params.min_snr_db / 10.0)) : 0.0f;
  configured_ = true;
  return Status::ok();
}

Status Detector::configure_array(const RadarConfig& radar, const AngleParams& angle) {
  // The azimuth row's positions relative to its first element; slots and gains per element.
  az_count_ = va_.az_count;
  double pos[kMaxElements] = {};
  for (int j = 0; j < az_count_; ++j) {
    const int n = va_.az_index[static_cast<std::size_t>(j)];
    az_elem_[static_cast<std::size_t>(j)] = n;
    pos[j] = va_.element[static_cast<std::size_t>(n)].az -
             va_.element[static_cast<std::size_t>(va_.az_index[0])].az;
  }
  FMCWTRACK_RETURN_IF_ERROR(angle_.configure(az_count_, pos, angle));
  const ChannelCalibration& cal = radar.calibration;
  calibrate_ = false;
  for (int n = 0; n < va_.count; ++n) {
    const VirtualElement& e = va_.element[static_cast<std::size_t>(n)];
    slot_of_[static_cast<std::size_t>(n)] = e.slot;
    cfloat g(1.0f, 0.0f);
    if (e.tx < cal.num_tx) g = cal.gain[static_cast<std::size_t>(e.tx * kMaxRx + e.rx)];
    gain_[static_cast<std::size_t>(n)] = g;
    if (g != cfloat(1.0f, 0.0f)) calibrate_ = true;
  }
  range_bias_ = static_cast<float>(cal.range_bias_m);
  has_elevation_ = va_.has_elevation();
  if (has_elevation_) FMCWTRACK_RETURN_IF_ERROR(elevation_.configure(va_));
  return Status::ok();
}

void Detector::make_frame(DetectionFrame* frame) const {
  frame->detections.reset_capacity(capacity_.max_detections);
  frame->stats = DetectionStats{};
}

bool Detector::stronger(const Peak& a, const Peak& b) noexcept {
  if (a.power != b.power) return a.power > b.power;
  if (a.k != b.k) return a.k < b.k;
  return a.d < b.d;
}

const cfloat* Detector::covariance(int k) noexcept {
  const RangeDopplerShape& s = rd_.shape();
  const int V = s.elements, L = s.loops;
  cfloat* R = cov_.data() + static_cast<std::size_t>(k) * V * V;
  if (cov_ready_[static_cast<std::size_t>(k)]) return R;
  // Over the chirps of range bin k: by Parseval, sum over Doppler bins of Y Y^H equals L times
  // the sum over loops of the (Doppler-windowed) range-FFT snapshots x x^H.
  const cfloat* Y = rd_.spectrum() + static_cast<std::size_t>(k) * V * L;
  // Eight independent partial sums per pair (fixed order: deterministic) let the compiler
  // vectorise what would otherwise be a strictly sequential float reduction.
  constexpr int kLanes = 8;
  const float inv = 1.0f / static_cast<float>(L);
  for (int i = 0; i < V; ++i) {
    const float* fi = reinterpret_cast<const float*>(Y + static_cast<std::size_t>(i) * L);
    for (int j = i; j < V; ++j) {
      const float* fj = reinterpret_cast<const float*>(Y + static_cast<std::size_t>(j) * L);
      float ar[kLanes] = {}, ai[kLanes] = {};
      int d0 = 0;
      for (; d0 + kLanes <= L; d0 += kLanes) {
        for (int u = 0; u < kLanes; ++u) {
          const int d = d0 + u;
          const float xr = fi[2 * d], xi = fi[2 * d + 1], yr = fj[2 * d], yi = fj[2 * d + 1];
          ar[u] += xr * yr + xi * yi;
          ai[u] += xi * yr - xr * yi;
        }
      }
      for (int d = d0; d < L; ++d) {
        const float xr = fi[2 * d], xi = fi[2 * d + 1], yr = fj[2 * d], yi = fj[2 * d + 1];
        ar[0] += xr * yr + xi * yi;
        ai[0] += xi * yr - xr * yi;
      }
      float re = 0.0f, im = 0.0f;
      for (int u = 0; u < kLanes; ++u) {
        re += ar[u];
        im += ai[u];
      }
      R[i * V + j] = cfloat(re * inv, im * inv);
      R[j * V + i] = cfloat(re * inv, -im * inv);
    }
  }
  cov_ready_[static_cast<std::size_t>(k)] = 1;
  return R;
}

void Detector::local_covariance(int k, int d, int span, cfloat* out) const noexcept {
  const RangeDopplerShape& s = rd_.shape();
  const int V = s.elements, L = s.loops;
  const cfloat* Y = rd_.spectrum() + static_cast<std::size_t>(k) * V * L;
  float re[kMaxElements * kMaxElements] = {}, im[kMaxElements * kMaxElements] = {};
  for (int j = -span; j <= span; ++j) {
    int dd = (d + j) % L;
    if (dd < 0) dd += L;
    cfloat y[kMaxElements];
    for (int n = 0; n < V; ++n)
      y[n] = Y[static_cast<std::size_t>(n) * L + static_cast<std::size_t>(dd)];
    for (int a = 0; a < V; ++a)
      for (int b = a; b < V; ++b) {
        re[a * V + b] += y[a].real() * y[b].real() + y[a].imag() * y[b].imag();
        im[a * V + b] += y[a].imag() * y[b].real() - y[a].real() * y[b].imag();
      }
  }
  const float inv = 1.0f / static_cast<float>(2 * span + 1);
  for (int a = 0; a < V; ++a)
    for (int b = a; b < V; ++b) {
      out[a * V + b] = cfloat(re[a * V + b] * inv, im[a * V + b] * inv);
      out[b * V + a] = cfloat(re[a * V + b] * inv, -im[a * V + b] * inv);
    }
}

static float to_db(float p) noexcept { return p > 0.0f ? 10.0f * std::log10(p) : kFloorDb; }

static float parabolic_offset(float a, float b, float c) noexcept {
  const float den = a - 2.0f * b + c;
  if (!(den < 0.0f)) return 0.0f;
  return std::clamp(0.5f * (a - c) / den, -0.5f, 0.5f);
}

Status Detector::process(const cfloat* cube, std::size_t count, DetectionFrame* out) noexcept {
  if (!configured_) return Status(StatusCode::kNotConfigured, "detector", "not configured");
  if (out == nullptr || out->detections.capacity() == 0)
    return Status::invalid("frame", "output frame is not sized (call make_frame)");
  out->detections.clear();
  out->stats = DetectionStats{};
  DetectionStats& st = out->stats;
  std::size_t bad = 0;
  FMCWTRACK_RETURN_IF_ERROR(rd_.process(cube, count, &bad));
  st.nonfinite_samples = static_cast<std::uint32_t>(bad);
  const RangeDopplerShape& s = rd_.shape();
  const int N = s.samples, L = s.loops, V = s.elements, T = s.num_tx, M = az_count_;
  const float* power = rd_.power();
  const std::size_t nhits = cfar_.process(power, hit_.data(), noise_.data(), hit_index_.data());
  st.cfar_hits = static_cast<std::uint32_t>(nhits);

  const bool sidelobe = params_.peak.peak_selection == PeakSelectionMode::kSidelobe;
  // Step 6: pooling, keeping the strongest max_peaks in a heap whose top is the weakest.
  peaks_.clear();
  const std::size_t cap = capacity_.max_peaks;
  std::uint32_t npeaks = 0;
  // The hits in increasing flat index, i.e. the row-major order of a scan of the mask.
  const auto Ls = static_cast<std::uint32_t>(L);
  for (std::size_t h = 0; h < nhits; ++h) {
    const std::uint32_t idx = hit_index_[h];
    const int k = static_cast<int>(idx / Ls), d = static_cast<int>(idx % Ls);
    // Sidelobe selection: peaks outside the range limits still explain their sidelobes.
    if (!sidelobe && (k < min_bin_ || k > max_bin_)) continue;
    // Cheapest test first: a peak below the SNR floor is dropped whatever its neighbours.
    if (power[idx] < min_snr_ratio_ * noise_[idx]) continue;
    if (!is_pooled_peak(power, N, L, k, d, params_.pooling)) continue;
    ++npeaks;
    Peak p{power[idx], noise_[idx], k, d};
    if (peaks_.size() < cap) {
      peaks_.push_back(p);
      std::push_heap(peaks_.begin(), peaks_.end(), stronger);
    } else {
      st.overflow = true;
      if (stronger(p, peaks_.front())) {
        std::pop_heap(peaks_.begin(), peaks_.end(), stronger);
        peaks_.back() = p;
        std::push_heap(peaks_.begin(), peaks_.end(), stronger);
      }
    }
  }
  st.peaks = npeaks;
  st.peaks_kept = static_cast<std::uint32_t>(peaks_.size());
  std::sort(peaks_.begin(), peaks_.end(), stronger);

  // Step 6b: sidelobe-aware selection and the range-edge bins.
  {
    const std::size_t n = peaks_.size();
    for (std::size_t i = 0; i < n; ++i) cand_[i] = {peaks_[i].power, peaks_[i].k, peaks_[i].d};
    select_.select(cand_.data(), n, keep_.data());
    std::size_t w = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const int k = peaks_[i].k;
      if (keep_[i] && k >= min_bin_ && k <= max_bin_) peaks_[w++] = peaks_[i];
    }
    st.suppressed = static_cast<std::uint32_t>(n - w);
    peaks_.resize(w);  // shrinks: no allocation
    st.peaks_kept = static_cast<std::uint32_t>(w);
  }

  std::fill(cov_ready_.begin(), cov_ready_.end(), std::uint8_t{0});
  const bool capon = params_.angle.angle_method == AngleMethod::kCapon;
  const float az_sign = radar_.azimuth_sign < 0 ? -1.0f : 1.0f;
  cfloat comp[kMaxTx];
  cfloat cz[kMaxElements];  // per cube element: TDM compensation of its slot, times its gain
  cfloat z[kMaxElements];   // compensated snapshot of every element (elevation)
  cfloat y[kMaxElements];
  cfloat Rc[kMaxElements * kMaxElements];
  AnglePeak ap[16];
  for (const Peak& p : peaks_) {
    const int k = p.k, d = p.d;
    const float* row = power + static_cast<std::size_t>(k) * L;
    const float cell_db = to_db(row[d]);
    // Sub-bin range and Doppler: parabolas through the dB values around the peak.
    float dk = 0.0f;
    if (k > 0 && k < N - 1)
      dk = parabolic_offset(to_db(power[(k - 1) * L + d]), cell_db, to_db(power[(k + 1) * L + d]));
    const float dd =
        parabolic_offset(to_db(row[(d + L - 1) % L]), cell_db, to_db(row[(d + 1) % L]));
    float sd = static_cast<float>(signed_doppler_bin(d, L)) + dd;
    // Keep the interpolated bin inside [-L/2, L/2): this is what makes the compensation right
    // on both sides of the Doppler wrap.
    if (sd >= 0.5f * static_cast<float>(L)) sd -= static_cast<float>(L);
    if (sd < -0.5f * static_cast<float>(L)) sd += static_cast<float>(L);
    // Step 7: slot t transmits t chirps later: its elements carry exp(j*2*pi*t*sd/(L*T)).
    // Slots 0 and 1 from their phase; slot t >= 2 as the t-th power of slot 1's phasor, in
    // double (one sincos per peak whatever the number of TX).
    double c1 = 1.0, s1 = 0.0, ct = 1.0, sn = 0.0;
    for (int t = 0; t < T; ++t) {
      const double ph =
          params_.tdm_compensation ? -2.0 * kPi * t * sd / (static_cast<double>(L) * T) : 0.0;
      if (ph == 0.0) {
        // Phase +-0 (slot 0, or no compensation): cos = 1 and sin = the signed zero, exactly.
        comp[t] = cfloat(1.0f, static_cast<float>(ph));
        continue;
      }
      if (t == 1) {
        c1 = ct = std::cos(ph);
        s1 = sn = std::sin(ph);
      } else {
        const double c = ct * c1 - sn * s1;
        sn = ct * s1 + sn * c1;
        ct = c;
      }
      comp[t] = cfloat(static_cast<float>(ct), static_cast<float>(sn));
    }
    for (int n = 0; n < V; ++n) {
      cz[n] = comp[slot_of_[static_cast<std::size_t>(n)]];
      if (calibrate_) cz[n] *= gain_[static_cast<std::size_t>(n)];
    }
    int nang = 0;
    if (capon) {
      cfloat local[kMaxElements * kMaxElements];
      const int span = params_.angle.capon_doppler_span;
      const cfloat* Rk = local;
      if (span > 0) {
        local_covariance(k, d, span, local);
      } else {
        Rk = covariance(k);
      }
      for (int i = 0; i < M; ++i) {
        const int a = az_elem_[static_cast<std::size_t>(i)];
        for (int j = 0; j < M; ++j) {
          const int b = az_elem_[static_cast<std::size_t>(j)];
          Rc[i * M + j] = Rk[a * V + b] * cz[a] * std::conj(cz[b]);
        }
      }
      nang = angle_.estimate_capon(Rc, ap, 16);
      if (nang == 0) ++st.capon_failures;
    }
    if (!capon || has_elevation_) {
      const cfloat* Y = rd_.spectrum() + static_cast<std::size_t>(k) * V * L;
      for (int n = 0; n < V; ++n) z[n] = Y[static_cast<std::size_t>(n) * L + d] * cz[n];
    }
    if (!capon) {
      for (int j = 0; j < M; ++j) y[j] = z[az_elem_[static_cast<std::size_t>(j)]];
      nang = angle_.estimate_fft(y, ap, 16);
      // Further angle peaks must stand above the beam pattern's sidelobes of the strongest.
      if (sidelobe && nang > 1) {
        int best = 0;
        for (int a = 1; a < nang; ++a)
          if (ap[a].rel_db > ap[best].rel_db) best = a;
        const int P = angle_.bins();
        const float margin_db = static_cast<float>(params_.peak.sidelobe_margin_db);
        int w = 0;
        for (int a = 0; a < nang; ++a) {
          int db = ap[a].bin - ap[best].bin;
          db = db < 0 ? -db : db;
          db = std::min(db, P - db);
          const float env = env_a_[static_cast<std::size_t>(db)];
          if (a == best || ap[a].rel_db > 10.0f * std::log10(env) + margin_db) ap[w++] = ap[a];
        }
        nang = w;
      }
    }
    float range = (static_cast<float>(k) + dk) * static_cast<float>(range_res_);
    if (range_bias_ != 0.0f) range -= range_bias_;
    const float vel = sd * static_cast<float>(vel_res_);
    const float noise_db = p.noise > 0.0f ? 10.0f * std::log10(p.noise) : kFloorDb;
    bool full = false;
    for (int a = 0; a < nang; ++a) {
      Detection det;
      det.range_m = range;
      // No angle measured (one virtual element): azimuth exactly 0, so x = 0 and y = range.
      if (has_elevation_ && ap[a].bin != kNoAngleBin) {
        // The azimuth row measures u = sin(az) cos(el); the rows give sin(el).
        float su = ap[a].sin_az;
        float se = elevation_.estimate_sin(z, su);
        elevation_.refine(z, &su, &se);
        det.elevation_rad = std::asin(se);
        const float ce = std::cos(det.elevation_rad);
        const float sa = ce > 1e-6f ? su / ce : 0.0f;
        det.azimuth_rad = az_sign * std::asin(std::clamp(sa, -1.0f, 1.0f));
        spherical_to_xyz(range, det.azimuth_rad, det.elevation_rad, &det.x_m, &det.y_m, &det.z_m);
      } else {
        det.azimuth_rad = ap[a].bin == kNoAngleBin
                              ? 0.0f
                              : az_sign * std::asin(std::clamp(ap[a].sin_az, -1.0f, 1.0f));
        polar_to_xy(range, det.azimuth_rad, &det.x_m, &det.y_m);
      }
      det.velocity_mps = vel;
      det.amplitude_db = cell_db + ap[a].rel_db;
      det.snr_db = cell_db - noise_db;
      det.range_bin = k;
      det.doppler_bin = signed_doppler_bin(d, L);
      det.angle_bin = ap[a].bin;
      if (!(std::isfinite(det.range_m) && std::isfinite(det.x_m) && std::isfinite(det.y_m) &&
            std::isfinite(det.velocity_mps) && std::isfinite(det.amplitude_db) &&
            std::isfinite(det.snr_db))) {  // huge finite samples: the power overflowed float
        ++st.nonfinite_cells;
        continue;
      }
      if (!out->detections.push_back(det)) {
        full = true;
        break;
      }
    }
    if (full) {
      st.overflow = true;
      break;
    }
  }
  st.detections = static_cast<std::uint32_t>(out->detections.size());
  return Status::ok();
}

}  // namespace fmcwtrack
