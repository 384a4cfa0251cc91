// Clustering (Clusterer::process, both modes) fed arbitrary plot sets. Input layout:
//   uint8 mode flags (bit 0 standard, 1 seed reference, 2-4 switch off the noise rule / velocity
//   gate / amplitude gate), uint8 eps index, uint8 min_pts, uint8 velocity-scale index,
//   uint8 expand flag, uint16 expand count, then plots as raw float32 quadruples (x, y, A, V):
//   any bit pattern, so NaN, Inf, huge and denormal values and exact duplicates all occur.
//   With the expand flag, the plots given are repeated (shifted by a tiny step) to `count`
//   plots, so that frames of thousands of plots (beyond max_plots) are reached.
// Contract: OK for any plots; labels in [-1, clusters); the stats add up; every feature of a
// cluster is finite when its plots are finite; processing the same input twice gives the same
// labels and features bit for bit. ASan/UBSan see everything else.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "fmcwtrack/cluster/dbscan.hpp"
#include "fuzz_support.hpp"

namespace {

constexpr std::size_t kMaxPlots = 2048;
constexpr std::size_t kMaxClusters = 64;

std::string header(std::uint8_t flags, std::uint8_t eps, std::uint8_t min_pts, std::uint8_t alpha,
                   std::uint8_t expand, std::uint16_t count) {
  std::string h(7, '\0');
  h[0] = static_cast<char>(flags);
  h[1] = static_cast<char>(eps);
  h[2] = static_cast<char>(min_pts);
  h[3] = static_cast<char>(alpha);
  h[4] = static_cast<char>(expand);
  std::memcpy(&h[5], &count, 2);
  return h;
}

std::string plots(const std::vector<fmcwtrack::Plot>& p) {
  std::string s(p.size() * sizeof(fmcwtrack::Plot), '\0');
  if (!p.empty()) std::memcpy(&s[0], p.data(), s.size());
  return s;
}

bool same(const fmcwtrack::ClusterFrame& a, const fmcwtrack::ClusterFrame& b) {
  if (a.labels.size() != b.labels.size() || a.features.size() != b.features.size()) return false;
  if (a.labels.size() > 0 &&
      std::memcmp(a.labels.data(), b.labels.data(), a.labels.size() * sizeof(a.labels[0])) != 0)
    return false;
  return a.features.size() == 0 || std::memcmp(a.features.data(), b.features.data(),
                                               a.features.size() * sizeof(a.features[0])) == 0;
}

}  // namespace

void fuzz_seeds(fmcwtrack::fuzz::SeedWriter& out) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.add("two-objects", header(0, 3, 3, 0, 0, 0) + plots({{1, 10, 20, 1},
                                                           {1.3f, 10.2f, 22, 1.1f},
                                                           {0.8f, 9.9f, 18, 0.9f},
                                                           {-4, 12, 30, -2},
                                                           {-4.2f, 12.1f, 28, -2.1f}}));
  out.add("standard",
          header(1, 3, 2, 0, 0, 0) + plots({{0, 5, 10, 0}, {0.5f, 5, 10, 0}, {5, 5, 10, 0}}));
  out.add("nonfinite", header(0, 3, 1, 2, 0, 0) + plots({{nan, 1, 1, 1},
                                                         {inf, 1, 1, 1},
                                                         {1, -inf, 1, 1},
                                                         {1, 1, 1, nan},
                                                         {1, 1, 1, 1},
                                                         {1e-42f, 1e-42f, 1e-42f, 1e-42f}}));
  out.add("huge", header(2, 7, 1, 5, 0, 0) + plots({{3e38f, 3e38f, 3e38f, 3e38f},
                                                    {-3e38f, 3e38f, -3e38f, 3e38f},
                                                    {3e38f, -3e38f, 0, 0},
                                                    {0, 0, 3e38f, -3e38f}}));
  out.add("duplicates", header(0, 1, 3, 0, 0, 0) +
                            plots({{2, 2, 5, 1}, {2, 2, 5, 1}, {2, 2, 5, 1}, {2, 2, 5, 1}}));
  out.add("thousands",
          header(0, 3, 3, 1, 1, 3000) + plots({{0, 1, 10, 0.5f}, {0.2f, 1, 12, 0.5f}}));
  out.add("empty", header(0, 3, 3, 0, 0, 0));
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fmcwtrack::fuzz::Reader in(data, size);
  const auto flags = in.take<std::uint8_t>();
  static const float kEps[8] = {0.01f, 0.3f, 0.7f, 1.0f, 2.0f, 5.0f, 100.0f, 1e30f};
  static const float kAlpha[6] = {0.0f, 0.1f, 0.5f, 2.0f, 1e-30f, 1e30f};
  fmcwtrack::ClusterParams params;
  params.mode = (flags & 1) ? fmcwtrack::ClusterMode::kStandard : fmcwtrack::ClusterMode::kPaper;
  params.gate_reference =
      (flags & 2) ? fmcwtrack::GateReference::kSeed : fmcwtrack::GateReference::kReaching;
  params.amplitude_noise_rule = (flags & 4) == 0;
  params.velocity_gate = (flags & 8) == 0;
  params.amplitude_gate = (flags & 16) == 0;
  params.eps_m = kEps[in.take<std::uint8_t>() % 8];
  params.min_pts = 1 + in.take<std::uint8_t>() % 8;
  params.velocity_scale_s = kAlpha[in.take<std::uint8_t>() % 6];
  const bool expand = (in.take<std::uint8_t>() & 1) != 0;
  const std::size_t count = in.take<std::uint16_t>() % 6000;

  std::vector<fmcwtrack::Plot> given(in.rest_size() / sizeof(fmcwtrack::Plot));
  if (!given.empty()) std::memcpy(given.data(), in.rest(), given.size() * sizeof(given[0]));
  std::vector<fmcwtrack::Plot> p = given;
  if (expand && !given.empty()) {
    p.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      fmcwtrack::Plot q = given[i % given.size()];
      const float step = 0.05f * static_cast<float>(i / given.size());
      q.x_m += step;
      q.y_m += 0.5f * step;
      p[i] = q;
    }
  }

  // One clusterer for the whole run (configure allocates); set_params per input.
  static fmcwtrack::Clusterer c;
  static fmcwtrack::ClusterFrame a, b;
  const fmcwtrack::ClusterCapacity cap{kMaxPlots, kMaxClusters};
  if (!c.configured()) {
    FUZZ_CHECK(c.configure(cap, fmcwtrack::ClusterParams{}).is_ok());
    a.reserve(cap);
    b.reserve(cap);
  }
  if (!c.set_params(params).is_ok()) return 0;
  const fmcwtrack::Plot* ptr = p.empty() ? nullptr : p.data();
  fmcwtrack::Plot dummy;
  if (ptr == nullptr) ptr = &dummy;  // n = 0: any valid pointer
  FUZZ_CHECK(c.process(ptr, p.size(), &a).is_ok());
  FUZZ_CHECK(c.process(ptr, p.size(), &b).is_ok());
  FUZZ_CHECK(same(a, b));

  const fmcwtrack::ClusterStats& st = a.stats;
  const std::size_t kept = p.size() < kMaxPlots ? p.size() : kMaxPlots;
  FUZZ_CHECK(a.labels.size() == kept);
  FUZZ_CHECK(st.input_plots == p.size());
  FUZZ_CHECK(st.processed_plots + st.skipped_nonfinite + st.plots_dropped == p.size());
  FUZZ_CHECK(st.plots_dropped == p.size() - kept);
  FUZZ_CHECK(a.features.size() == st.clusters && st.clusters <= kMaxClusters);
  std::vector<std::int32_t> members(st.clusters, 0);
  for (std::size_t i = 0; i < a.labels.size(); ++i) {
    const std::int32_t l = a.labels[i];
    FUZZ_CHECK(l >= -1 && l < static_cast<std::int32_t>(st.clusters));
    if (l >= 0) {
      const fmcwtrack::Plot& q = p[i];
      FUZZ_CHECK(std::isfinite(q.x_m) && std::isfinite(q.y_m) && std::isfinite(q.amplitude_db) &&
                 std::isfinite(q.velocity_mps));
      ++members[static_cast<std::size_t>(l)];
    }
  }
  for (std::size_t k = 0; k < st.clusters; ++k) {
    const fmcwtrack::ClusterFeatures& f = a.features[k];
    FUZZ_CHECK(f.count == members[k] && f.count >= 1);
    FUZZ_CHECK(f.bx_min_m <= f.bx_max_m && f.by_min_m <= f.by_max_m);
    FUZZ_CHECK(!std::isnan(f.px_m) && !std::isnan(f.py_m) && !std::isnan(f.vr_mps) &&
               !std::isnan(f.amplitude_db) && !std::isnan(f.area_m2));
  }
  return 0;
}
