#include "fmcwtrack/detect/cfar.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace fmcwtrack {

namespace {
constexpr int kSumRows = 4;  // rows whose Doppler sums run interleaved (process_2d)
}  // namespace

Status parse_cfar_type(const char* name, CfarType* out) {
  if (std::strcmp(name, "ca") == 0) {
    *out = CfarType::kCa;
  } else if (std::strcmp(name, "go") == 0) {
    *out = CfarType::kGo;
  } else if (std::strcmp(name, "so") == 0) {
    *out = CfarType::kSo;
  } else if (std::strcmp(name, "os") == 0) {
    *out = CfarType::kOs;
  } else {
    return Status::invalid("cfar_type", "must be one of ca, go, so, os");
  }
  return Status::ok();
}

Status parse_cfar_mode(const char* name, CfarMode* out) {
  if (std::strcmp(name, "2d") == 0) {
    *out = CfarMode::kTwoD;
  } else if (std::strcmp(name, "cross") == 0) {
    *out = CfarMode::kCross;
  } else {
    return Status::invalid("cfar_mode", "must be 2d or cross");
  }
  return Status::ok();
}

Status parse_cfar_threshold(const char* name, CfarThreshold* out) {
  if (std::strcmp(name, "pfa") == 0) {
    *out = CfarThreshold::kPfa;
  } else if (std::strcmp(name, "offset") == 0) {
    *out = CfarThreshold::kOffsetDb;
  } else {
    return Status::invalid("cfar_threshold", "must be pfa or offset");
  }
  return Status::ok();
}

const char* cfar_type_name(CfarType t) {
  switch (t) {
    case CfarType::kCa:
      return "ca";
    case CfarType::kGo:
      return "go";
    case CfarType::kSo:
      return "so";
    case CfarType::kOs:
      return "os";
  }
  return "?";
}
const char* cfar_mode_name(CfarMode m) { return m == CfarMode::kTwoD ? "2d" : "cross"; }
const char* cfar_threshold_name(CfarThreshold t) {
  return t == CfarThreshold::kPfa ? "pfa" : "offset";
}

Status validate_cfar_params(const CfarParams& p, int range_bins, int doppler_bins) {
  if (p.cfar_guard_range < 0) return Status::invalid("cfar_guard_range", "must be >= 0");
  if (p.cfar_guard_doppler < 0) return Status::invalid("cfar_guard_doppler", "must be >= 0");
  if (p.cfar_window_range <= p.cfar_guard_range)
    return Status::invalid("cfar_guard_range", "must be smaller than cfar_window_range");
  if (p.cfar_window_doppler <= p.cfar_guard_doppler)
    return Status::invalid("cfar_guard_doppler", "must be smaller than cfar_window_doppler");
  if (2 * p.cfar_window_range + 1 > range_bins)
    return Status::invalid("cfar_window_range", "window is longer than the range axis");
  if (2 * p.cfar_window_doppler + 1 > doppler_bins)
    return Status::invalid("cfar_window_doppler", "window is longer than the Doppler axis");
  if (!(p.cfar_pfa > 0.0 && p.cfar_pfa < 1.0))
    return Status::invalid("cfar_pfa", "must be in (0, 1)");
  if (!std::isfinite(p.cfar_threshold_db))
    return Status::invalid("cfar_threshold_db", "must be finite");
  if (!(p.cfar_os_rank > 0.0 && p.cfar_os_rank <= 1.0))
    return Status::invalid("cfar_os_rank", "must be in (0, 1]");
  return Status::ok();
}

// P(X > tau*Z) for X ~ Gamma(K), Z ~ Gamma(M), M = cells*K, tau = scale/cells. For integer K:
// (1+tau)^-M * sum_{i<K} C(M+i-1, i) (tau/(1+tau))^i.
double ca_cfar_pfa(double scale, int cells, int shape) {
  if (cells <= 0 || shape <= 0) return 1.0;
  const double tau = scale / cells;
  const double M = static_cast<double>(cells) * shape;
  const double lq = std::log(tau / (1.0 + tau));
  const double base = -M * std::log1p(tau) - std::lgamma(M);
  double sum = 0.0;
  for (int i = 0; i < shape; ++i) {
    const double lt = base + std::lgamma(M + i) - std::lgamma(i + 1.0) + (i > 0 ? i * lq : 0.0);
    sum += std::exp(lt);
  }
  return sum;
}

double ca_cfar_scale(double pfa, int cells, int shape) {
  double lo = 0.0, hi = 1.0;
  while (ca_cfar_pfa(hi, cells, shape) > pfa && hi < 1e12) hi *= 2.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (ca_cfar_pfa(mid, cells, shape) > pfa) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return hi;
}

Status Cfar::configure(int range_bins, int doppler_bins, int elements, const CfarParams& params) {
  FMCWTRACK_RETURN_IF_ERROR(validate_cfar_params(params, range_bins, doppler_bins));
  if (elements < 1) return Status::invalid("elements", "must be >= 1");
  N_ = range_bins;
  L_ = doppler_bins;
  K_ = elements;
  params_ = params;
  const int wr = params.cfar_window_range, gr = params.cfar_guard_range;
  const int wd = params.cfar_window_doppler, gd = params.cfar_guard_doppler;
  const int max_cells = (2 * wr + 1) * (2 * wd + 1);
  scale_by_cells_.assign(static_cast<std::size_t>(max_cells) + 1, 0.0);
  // Every training count that can occur (range edges cut the window).
  std::vector<char> used(scale_by_cells_.size(), 0);
  for (int k = 0; k < N_; ++k) {
    const int rows_out = std::min(N_, k + wr + 1) - std::max(0, k - wr);
    const int rows_g = std::min(N_, k + gr + 1) - std::max(0, k - gr);
    const int lead = std::max(0, k - gr) - std::max(0, k - wr);
    const int lag = std::min(N_, k + wr + 1) - std::min(N_, k + gr + 1);
    int total, half_a, half_b;
    if (params.cfar_mode == CfarMode::kTwoD) {
      total = rows_out * (2 * wd + 1) - rows_g * (2 * gd + 1);
      const int own_row = 2 * (wd - gd);
      half_a = (std::max(0, k) - std::max(0, k - wr)) * (2 * wd + 1) -
               (k - std::max(0, k - gr)) * (2 * gd + 1) + own_row / 2;
      half_b = total - half_a;
    } else {
      total = lead + lag;
      half_a = lead;
      half_b = lag;
    }
    for (int c : {total, half_a, half_b}) {
      if (c > 0 && c <= max_cells) used[static_cast<std::size_t>(c)] = 1;
    }
  }
  const int dcells = 2 * (wd - gd);
  used[static_cast<std::size_t>(dcells)] = 1;
  used[static_cast<std::size_t>(dcells / 2)] = 1;  // GO/SO halves along Doppler
  for (std::size_t c = 1; c < used.size(); ++c) {
    if (!used[c]) continue;
    scale_by_cells_[c] = params.cfar_threshold == CfarThreshold::kPfa
                             ? ca_cfar_scale(params.cfar_pfa, static_cast<int>(c), K_)
                             : std::pow(10.0, params.cfar_threshold_db / 10.0);
  }
  const std::size_t map = static_cast<std::size_t>(N_) * static_cast<std::size_t>(L_);
  // 2-D rings: 2 * wr + 1 prefix rows read per cell, kSumRows summed ahead, one to spare.
  ring_rows_ = (2 * wr + 2 + kSumRows + kSumRows - 1) / kSumRows * kSumRows;
  const std::size_t ring = static_cast<std::size_t>(ring_rows_) * static_cast<std::size_t>(L_);
  row_out_.assign(ring, 0.0);
  row_guard_.assign(ring, 0.0);
  prefix_out_.assign(ring, 0.0);
  prefix_guard_.assign(ring, 0.0);
  lead_.assign(static_cast<std::size_t>(L_), 0.0f);
  lag_.assign(static_cast<std::size_t>(L_), 0.0f);
  row_prefix_.assign(static_cast<std::size_t>(L_ + 2 * wd + 1) * kSumRows, 0.0);
  row_est_.assign(static_cast<std::size_t>(L_), 0.0);
  row_scale_.assign(static_cast<std::size_t>(L_), 0.0);
  os_buf_.assign(static_cast<std::size_t>(max_cells), 0.0f);
  noise_range_.assign(map, 0.0f);
  return Status::ok();
}

double Cfar::scale_for(int cells) const noexcept {
  if (cells <= 0 || static_cast<std::size_t>(cells) >= scale_by_cells_.size()) return 0.0;
  return scale_by_cells_[static_cast<std::size_t>(cells)];
}

float Cfar::os_value(float* buf, int count) const noexcept {
  if (count <= 0) return 0.0f;
  int r = static_cast<int>(params_.cfar_os_rank * count) - 1;
  r = std::clamp(r, 0, count - 1);
  std::nth_element(buf, buf + r, buf + count);
  return buf[r];
}

std::size_t Cfar::process(const float* power, std::uint8_t* hit, float* noise,
                          std::uint32_t* hit_index) noexcept {
  if (N_ == 0) return 0;
  return params_.cfar_mode == CfarMode::kTwoD ? process_2d(power, hit, noise, hit_index)
                                              : process_cross(power, hit, noise, hit_index);
}

// Circular Doppler window sums of kRows consecutive rows (rows < kRows valid): out[r][d] =
// sum_{|j|<=w} p[r][d+j], guard likewise. Each row's sums are a running prefix in double over
// its extended row (the same additions in the same order for every row); the rows' chains are
// interleaved so that their add latencies overlap, and the wrap is a compare, not a modulo.
static void doppler_sums(const float* p, int rows, int L, int w, int g, double* ext_prefix,
                         double* out, double* guard) noexcept {
  const int E = L + 2 * w;
  const auto Ls = static_cast<std::size_t>(L);
  double acc[kSumRows] = {};
  for (int r = 0; r < kSumRows; ++r) ext_prefix[r] = 0.0;
  for (int j = 0; j < E; ++j) {
    int src = j - w;
    src += src < 0 ? L : 0;
    src -= src >= L ? L : 0;
    double* e = ext_prefix + static_cast<std::size_t>(j + 1) * kSumRows;
    for (int r = 0; r < kSumRows; ++r) {
      if (r < rows) acc[r] += static_cast<double>(p[static_cast<std::size_t>(r) * Ls + src]);
      e[r] = acc[r];
    }
  }
  // Cell d sits at extended index d + w.
  for (int r = 0; r < rows; ++r) {
    double* o = out + static_cast<std::size_t>(r) * Ls;
    double* gs = guard + static_cast<std::size_t>(r) * Ls;
    for (int d = 0; d < L; ++d) {
      o[d] = ext_prefix[static_cast<std::size_t>(d + 2 * w + 1) * kSumRows + r] -
             ext_prefix[static_cast<std::size_t>(d) * kSumRows + r];
      gs[d] = ext_prefix[static_cast<std::size_t>(d + w + g + 1) * kSumRows + r] -
              ext_prefix[static_cast<std::size_t>(d + w - g) * kSumRows + r];
    }
  }
}

namespace {
// One range row of the CA/GO/SO 2-D CFAR. The window sums are differences of the range prefixes
// of the Doppler-window sums (rows lo..hi of the prefix arrays), with the arithmetic of a
// per-cell evaluation. Pass 1 (pure double, no branches: it vectorises; the divisions run
// unconditionally, by 1 where a half is empty) gives each cell's estimate and scale; pass 2
// thresholds.
struct Row2d {
  const double *po_hi, *po_lo, *pg_hi, *pg_lo;  // prefix rows of the window and guard boxes
  const double *po_k, *pg_k;                    // prefix rows at the cell's own range
  const double *ro, *rg;                        // the cell row's own Doppler sums
  int total, near_cells, far_cells;
  double s_total, s_near, s_far;
};

void row_ca(const Row2d& r, int L, double* __restrict est, double* __restrict scale) noexcept {
  const double tot = r.total > 0 ? static_cast<double>(r.total) : 1.0;
  const bool any = r.total > 0;
  const double* __restrict po_hi = r.po_hi;
  const double* __restrict po_lo = r.po_lo;
  const double* __restrict pg_hi = r.pg_hi;
  const double* __restrict pg_lo = r.pg_lo;
  for (int d = 0; d < L; ++d) {
    const double sum = (po_hi[d] - po_lo[d]) - (pg_hi[d] - pg_lo[d]);
    const double q = sum / tot;
    est[d] = any ? q : 0.0;
    scale[d] = r.s_total;
  }
}

template <bool kGo>
void row_go_so(const Row2d& r, int L, double* __restrict est, double* __restrict scale) noexcept {
  const bool has_near = r.near_cells > 0, has_far = r.far_cells > 0;
  const double nc = has_near ? static_cast<double>(r.near_cells) : 1.0;
  const double fc = has_far ? static_cast<double>(r.far_cells) : 1.0;
  const double s_near = r.s_near, s_far = r.s_far;
  const double* __restrict po_hi = r.po_hi;
  const double* __restrict po_lo = r.po_lo;
  const double* __restrict pg_hi = r.pg_hi;
  const double* __restrict pg_lo = r.pg_lo;
  const double* __restrict po_k = r.po_k;
  const double* __restrict pg_k = r.pg_k;
  const double* __restrict ro = r.ro;
  const double* __restrict rg = r.rg;
  for (int d = 0; d < L; ++d) {
    const double sum = (po_hi[d] - po_lo[d]) - (pg_hi[d] - pg_lo[d]);
    const double own = 0.5 * (ro[d] - rg[d]);
    const double s_n = (po_k[d] - po_lo[d]) - (pg_k[d] - pg_lo[d]) + own;
    const double s_f = sum - s_n;
    const double q_n = s_n / nc, q_f = s_f / fc;
    const double m_n = has_near ? q_n : -1.0;
    const double m_f = has_far ? q_f : -1.0;
    // pick near: m_f < 0, or m_n >= 0 and (GO: m_n >= m_f; SO: not m_n >= m_f).
    const bool ge = kGo ? (m_n >= m_f) : !(m_n >= m_f);
    const bool pick_near = (m_f < 0.0) | ((m_n >= 0.0) & ge);
    est[d] = pick_near ? m_n : m_f;
    scale[d] = pick_near ? s_near : s_far;
  }
}
}  // namespace

std::size_t Cfar::process_2d(const float* power, std::uint8_t* hit, float* noise,
                             std::uint32_t* hit_index) noexcept {
  const int L = L_, N = N_;
  const int wr = params_.cfar_window_range, gr = params_.cfar_guard_range;
  const int wd = params_.cfar_window_doppler, gd = params_.cfar_guard_doppler;
  const auto Ls = static_cast<std::size_t>(L);
  // Rows stream through rings of ring_rows_ slots (a multiple of kSumRows, more than the
  // 2 * wr + 1 prefix rows a cell reads plus the rows summed ahead): the Doppler sums of range
  // row j sit in slot j % ring_rows_, the range prefix over rows < i in slot i % ring_rows_,
  // with the values (and additions, in order) of whole-map arrays, in 4 x ring_rows_ rows of
  // doubles (57 KiB at 64 Doppler bins) instead of 4 x the map.
  const int C = ring_rows_;
  auto slot = [&](std::vector<double>& v, int i) {
    return v.data() + static_cast<std::size_t>(i % C) * Ls;
  };
  int rows_summed = 0;  // Doppler sums done for rows < rows_summed
  int prefixed = 0;     // prefix rows done for indices <= prefixed
  for (std::size_t d = 0; d < Ls; ++d) {
    prefix_out_[d] = 0.0;
    prefix_guard_[d] = 0.0;
  }
  // Makes prefix rows 0..i available (and the Doppler sums of rows < i).
  auto advance = [&](int i) {
    while (prefixed < i) {
      const int j = prefixed;  // prefix j + 1 = prefix j + row j
      if (j >= rows_summed) {
        doppler_sums(power + static_cast<std::size_t>(j) * Ls, std::min(kSumRows, N - j), L, wd, gd,
                     row_prefix_.data(), slot(row_out_, j), slot(row_guard_, j));
        rows_summed = j + std::min(kSumRows, N - j);
      }
      const double* ro = slot(row_out_, j);
      const double* rg = slot(row_guard_, j);
      const double* po = slot(prefix_out_, j);
      const double* pg = slot(prefix_guard_, j);
      double* no = slot(prefix_out_, j + 1);
      double* ng = slot(prefix_guard_, j + 1);
      for (std::size_t d = 0; d < Ls; ++d) {
        no[d] = po[d] + ro[d];
        ng[d] = pg[d] + rg[d];
      }
      ++prefixed;
    }
  };
  const int row_cells = 2 * wd + 1, guard_cells = 2 * gd + 1;
  const int own_train = row_cells - guard_cells;
  const CfarType type = params_.cfar_type;
  std::size_t hits = 0;
  for (int k = 0; k < N; ++k) {
    const int o_lo = std::max(0, k - wr), o_hi = std::min(N, k + wr + 1);
    const int g_lo = std::max(0, k - gr), g_hi = std::min(N, k + gr + 1);
    const int total = (o_hi - o_lo) * row_cells - (g_hi - g_lo) * guard_cells;
    const int near_cells = (k - o_lo) * row_cells - (k - g_lo) * guard_cells + own_train / 2;
    const int far_cells = total - near_cells;
    const std::size_t row = static_cast<std::size_t>(k) * Ls;
    if (type == CfarType::kOs) {
      const double s_total = scale_for(total);
      for (int d = 0; d < L; ++d) {
        int c = 0;
        for (int i = o_lo; i < o_hi; ++i) {
          const bool grow = i >= g_lo && i < g_hi;
          for (int j = -wd; j <= wd; ++j) {
            if (grow && j >= -gd && j <= gd) continue;
            int dd = d + j;
            dd += dd < 0 ? L : 0;
            dd -= dd >= L ? L : 0;
            os_buf_[static_cast<std::size_t>(c++)] =
                power[static_cast<std::size_t>(i) * Ls + static_cast<std::size_t>(dd)];
          }
        }
        const double est = os_value(os_buf_.data(), c);
        noise[row + d] = static_cast<float>(est);
        hit[row + d] = s_total > 0.0 && static_cast<double>(power[row + d]) > s_total * est;
      }
    } else {
      advance(o_hi);
      Row2d r{slot(prefix_out_, o_hi),
              slot(prefix_out_, o_lo),
              slot(prefix_guard_, g_hi),
              slot(prefix_guard_, g_lo),
              slot(prefix_out_, k),
              slot(prefix_guard_, k),
              slot(row_out_, k),
              slot(row_guard_, k),
              total,
              near_cells,
              far_cells,
              scale_for(total),
              scale_for(near_cells),
              scale_for(far_cells)};
      double* est = row_est_.data();
      double* scale = row_scale_.data();
      if (type == CfarType::kCa) {
        row_ca(r, L, est, scale);
      } else if (type == CfarType::kGo) {
        row_go_so<true>(r, L, est, scale);
      } else {
        row_go_so<false>(r, L, est, scale);
      }
      const float* p = power + row;
      float* nz = noise + row;
      std::uint8_t* h = hit + row;
      for (int d = 0; d < L; ++d) nz[d] = static_cast<float>(est[d]);
      for (int d = 0; d < L; ++d)
        h[d] = static_cast<std::uint8_t>((scale[d] > 0.0) &
                                         (static_cast<double>(p[d]) > scale[d] * est[d]));
    }
    // The row's hits (a few percent of the cells): whole 8-cell words of zeros are skipped.
    const std::uint8_t* h = hit + row;
    int d = 0;
    for (; d + 8 <= L; d += 8) {
      std::uint64_t word;
      std::memcpy(&word, h + d, sizeof word);
      if (word == 0) continue;
      for (int j = d; j < d + 8; ++j) {
        if (h[j] == 0) continue;
        if (hit_index != nullptr)
          hit_index[hits] = static_cast<std::uint32_t>(row + static_cast<std::size_t>(j));
        ++hits;
      }
    }
    for (; d < L; ++d) {
      if (h[d] == 0) continue;
      if (hit_index != nullptr)
        hit_index[hits] = static_cast<std::uint32_t>(row + static_cast<std::size_t>(d));
      ++hits;
    }
  }
  return hits;
}

void Cfar::range_intervals(int k, int window, int guard, Interval* lead,
                           Interval* lag) const noexcept {
  lead->lo = std::max(0, k - window);
  lead->hi = std::max(0, k - guard);
  lag->lo = std::min(N_, k + guard + 1);
  lag->hi = std::min(N_, k + window + 1);
}

std::size_t Cfar::process_cross(const float* power, std::uint8_t* hit, float* noise,
                                std::uint32_t* hit_index) noexcept {
  const int L = L_, N = N_;
  const int wr = params_.cfar_window_range, gr = params_.cfar_guard_range;
  const int wd = params_.cfar_window_doppler, gd = params_.cfar_guard_doppler;
  const auto Ls = static_cast<std::size_t>(L);
  const CfarType type = params_.cfar_type;
  float* sl = lead_.data();
  float* sg = lag_.data();
  // Pass 1: range axis. Direct sums of the (few) training rows, vectorised along Doppler: no
  // running-sum cancellation next to strong targets.
  for (int k = 0; k < N; ++k) {
    Interval lead, lag;
    range_intervals(k, wr, gr, &lead, &lag);
    const int nl = lead.hi - lead.lo, ng = lag.hi - lag.lo;
    const float s_all = static_cast<float>(scale_for(nl + ng));
    const float s_l = static_cast<float>(scale_for(nl)), s_g = static_cast<float>(scale_for(ng));
    const float* p = power + static_cast<std::size_t>(k) * Ls;
    float* nr = noise_range_.data() + static_cast<std::size_t>(k) * Ls;
    std::uint8_t* h = hit + static_cast<std::size_t>(k) * Ls;
    if (type == CfarType::kOs) {
      for (int d = 0; d < L; ++d) {
        int c = 0;
        for (int i = lead.lo; i < lead.hi; ++i)
          os_buf_[static_cast<std::size_t>(c++)] =
              power[static_cast<std::size_t>(i) * Ls + static_cast<std::size_t>(d)];
        for (int i = lag.lo; i < lag.hi; ++i)
          os_buf_[static_cast<std::size_t>(c++)] =
              power[static_cast<std::size_t>(i) * Ls + static_cast<std::size_t>(d)];
        nr[d] = os_value(os_buf_.data(), c);
        h[d] = p[d] > s_all * nr[d] ? 1 : 0;
      }
      continue;
    }
    // Training sums, blocked along Doppler so that each block's partial sums stay in registers
    // across the training rows (the same additions in the same order as a row-by-row loop).
    constexpr int kBlock = 16;
    int d0 = 0;
    for (; d0 + kBlock <= L; d0 += kBlock) {
      float al[kBlock] = {}, ag[kBlock] = {};
      for (int i = lead.lo; i < lead.hi; ++i) {
        const float* r = power + static_cast<std::size_t>(i) * Ls + static_cast<std::size_t>(d0);
        for (int u = 0; u < kBlock; ++u) al[u] += r[u];
      }
      for (int i = lag.lo; i < lag.hi; ++i) {
        const float* r = power + static_cast<std::size_t>(i) * Ls + static_cast<std::size_t>(d0);
        for (int u = 0; u < kBlock; ++u) ag[u] += r[u];
      }
      for (int u = 0; u < kBlock; ++u) {
        sl[d0 + u] = al[u];
        sg[d0 + u] = ag[u];
      }
    }
    for (int d = d0; d < L; ++d) {
      float al = 0.0f, ag = 0.0f;
      for (int i = lead.lo; i < lead.hi; ++i)
        al += power[static_cast<std::size_t>(i) * Ls + static_cast<std::size_t>(d)];
      for (int i = lag.lo; i < lag.hi; ++i)
        ag += power[static_cast<std::size_t>(i) * Ls + static_cast<std::size_t>(d)];
      sl[d] = al;
      sg[d] = ag;
    }
    if (type == CfarType::kCa || nl == 0 || ng == 0) {
      const float inv = 1.0f / static_cast<float>(nl + ng);
      for (int d = 0; d < L; ++d) {
        nr[d] = (sl[d] + sg[d]) * inv;
        h[d] = p[d] > s_all * nr[d] ? 1 : 0;
      }
      if (type != CfarType::kCa) {
        // One half is cut off by the range edge: GO and SO both use the remaining half.
        const float s_one = nl > 0 ? s_l : s_g;
        for (int d = 0; d < L; ++d) h[d] = p[d] > s_one * nr[d] ? 1 : 0;
      }
    } else {
      const float il = 1.0f / static_cast<float>(nl), ig = 1.0f / static_cast<float>(ng);
      const bool go = type == CfarType::kGo;
      for (int d = 0; d < L; ++d) {
        const float ml = sl[d] * il, mg = sg[d] * ig;
        const bool pick_lead = go ? ml >= mg : ml <= mg;
        nr[d] = pick_lead ? ml : mg;
        h[d] = p[d] > (pick_lead ? s_l : s_g) * nr[d] ? 1 : 0;
      }
    }
  }
  // Pass 2: Doppler axis (wrapping), only at cells that passed along range (a few percent).
  const int dcells = 2 * (wd - gd), half = wd - gd;
  const float sd_all = static_cast<float>(scale_for(dcells));
  const float sd_half = static_cast<float>(scale_for(half));
  const float inv_all = 1.0f / static_cast<float>(dcells);
  const float inv_half = 1.0f / static_cast<float>(half);
  std::size_t hits = 0;
  for (int k = 0; k < N; ++k) {
    const float* p = power + static_cast<std::size_t>(k) * Ls;
    std::uint8_t* h = hit + static_cast<std::size_t>(k) * Ls;
    std::memcpy(noise + static_cast<std::size_t>(k) * Ls,
                noise_range_.data() + static_cast<std::size_t>(k) * Ls, Ls * sizeof(float));
    for (int d = 0; d < L; ++d) {
      if (h[d] == 0) continue;
      float est, scale;
      if (type == CfarType::kOs) {
        int c = 0;
        for (int j = gd + 1; j <= wd; ++j) {
          const int lo = d - j, hi = d + j;
          os_buf_[static_cast<std::size_t>(c++)] =
              p[static_cast<std::size_t>(lo < 0 ? lo + L : lo)];
          os_buf_[static_cast<std::size_t>(c++)] =
              p[static_cast<std::size_t>(hi >= L ? hi - L : hi)];
        }
        est = os_value(os_buf_.data(), c);
        scale = sd_all;
      } else {
        // Same summation order as ever; the wrap is a compare, not an integer division (the
        // modulo was ~40 % of this pass at ~4k hits).
        float a = 0.0f, b = 0.0f;
        for (int j = gd + 1; j <= wd; ++j) {
          const int lo = d - j, hi = d + j;
          a += p[static_cast<std::size_t>(lo < 0 ? lo + L : lo)];
          b += p[static_cast<std::size_t>(hi >= L ? hi - L : hi)];
        }
        if (type == CfarType::kCa) {
          est = (a + b) * inv_all;
          scale = sd_all;
        } else {
          const float ml = a * inv_half, mg = b * inv_half;
          est = type == CfarType::kGo ? std::max(ml, mg) : std::min(ml, mg);
          scale = sd_half;
        }
      }
      h[d] = p[d] > scale * est ? 1 : 0;
      if (h[d] != 0 && hit_index != nullptr)
        hit_index[hits] = static_cast<std::uint32_t>(static_cast<std::size_t>(k) * Ls +
                                                     static_cast<std::size_t>(d));
      hits += h[d];
    }
  }
  return hits;
}

}  // namespace fmcwtrack
