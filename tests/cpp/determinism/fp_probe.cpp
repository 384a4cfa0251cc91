// fp_probe: prints the float results of kernels shaped like the chain's arithmetic, as exact bit
// patterns, so that two architectures (x86-64 and aarch64 under qemu, see tools/cross) can be
// compared value by value. `fp_probe --compare REF` recomputes, compares with REF (another
// machine's output) and prints, per kernel, how many values are bit-identical, the largest
// difference in ULPs and relative terms; it fails when a value is outside the tolerance.
//
// Kernels: scalar (polar -> Cartesian, a Horner polynomial, a dot product: code the compiler may
// contract into FMA), kalman (fixed-size Eigen 4x4 constant-velocity filter, 200 steps: Eigen
// packet code), fft (Eigen's kissfft, 256 points, magnitude in dB: what the detector does).
// The whole chain on a seeded scenario is compared by test_chain under qemu (docs/ecu.md).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cinttypes>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <unsupported/Eigen/FFT>
#include <utility>
#include <vector>

namespace {

using Values = std::vector<std::pair<std::string, std::vector<float>>>;

// A deterministic pseudo-random sequence (no <random>: its distributions are not portable).
struct Lcg {
  std::uint32_t s = 12345u;
  float next() {  // in [-1, 1)
    s = s * 1664525u + 1013904223u;
    return static_cast<float>(s >> 8) / 8388608.0f - 1.0f;
  }
};

std::vector<float> scalar_kernel() {
  std::vector<float> out;
  Lcg rng;
  float dot = 0.0f;
  for (int i = 0; i < 256; ++i) {
    const float r = 50.0f * (rng.next() + 1.0f);
    const float az = 1.2f * rng.next();
    const float x = r * std::sin(az);
    const float y = r * std::cos(az);
    const float d2 = x * x + y * y;  // a DBSCAN-style squared distance
    const float t = 0.1f * static_cast<float>(i);
    const float poly = ((0.25f * t + 0.5f) * t - 1.5f) * t + 2.0f;  // Horner: contractible
    dot += x * poly;
    out.push_back(x);
    out.push_back(y);
    out.push_back(d2);
    out.push_back(poly);
  }
  out.push_back(dot);
  return out;
}

std::vector<float> kalman_kernel() {
  using M4 = Eigen::Matrix4f;
  using V4 = Eigen::Vector4f;
  const float dt = 0.05f;
  M4 f = M4::Identity();
  f(0, 2) = dt;
  f(1, 3) = dt;
  M4 q = M4::Identity() * 0.01f;
  Eigen::Matrix<float, 2, 4> h = Eigen::Matrix<float, 2, 4>::Zero();
  h(0, 0) = 1.0f;
  h(1, 1) = 1.0f;
  const Eigen::Matrix2f r = Eigen::Matrix2f::Identity() * 0.25f;
  V4 x(0.0f, 10.0f, 1.0f, -0.5f);
  M4 p = M4::Identity();
  Lcg rng;
  std::vector<float> out;
  for (int k = 0; k < 200; ++k) {
    x = f * x;
    p = f * p * f.transpose() + q;
    const float t = dt * static_cast<float>(k + 1);
    // Two statements: the evaluation order of function arguments is unspecified, and gcc does
    // pick different orders on x86-64 and aarch64.
    const float noise_x = rng.next();
    const float noise_y = rng.next();
    const Eigen::Vector2f z(1.0f * t + 0.3f * noise_x, 10.0f - 0.5f * t + 0.3f * noise_y);
    const Eigen::Matrix2f s = h * p * h.transpose() + r;
    const Eigen::Matrix<float, 4, 2> k_gain = s.ldlt().solve(h * p).transpose();
    x += k_gain * (z - h * x);
    const M4 i_kh = M4::Identity() - k_gain * h;
    p = i_kh * p * i_kh.transpose() + k_gain * r * k_gain.transpose();  // Joseph form
    for (int i = 0; i < 4; ++i) out.push_back(x[i]);
    out.push_back(p.trace());
  }
  return out;
}

std::vector<float> fft_kernel() {
  const int n = 256;
  std::vector<std::complex<float>> in(n), spec;
  Lcg rng;
  for (int i = 0; i < n; ++i) {
    const float ph1 = 2.0f * 3.14159265f * 37.3f * static_cast<float>(i) / n;
    const float ph2 = 2.0f * 3.14159265f * 101.7f * static_cast<float>(i) / n;
    const float noise_re = rng.next();
    const float noise_im = rng.next();
    in[static_cast<std::size_t>(i)] = std::polar(1000.0f, ph1) + std::polar(80.0f, ph2) +
                                      std::complex<float>(5.0f * noise_re, 5.0f * noise_im);
  }
  Eigen::FFT<float> fft;
  fft.fwd(spec, in);
  std::vector<float> out;
  for (const auto& c : spec) out.push_back(10.0f * std::log10(std::norm(c) + 1e-12f));
  return out;
}

Values compute() {
  return {{"scalar", scalar_kernel()}, {"kalman", kalman_kernel()}, {"fft", fft_kernel()}};
}

std::uint32_t bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, 4);
  return b;
}
float from_bits(std::uint32_t b) {
  float v;
  std::memcpy(&v, &b, 4);
  return v;
}
// Distance in units in the last place (monotonic integer mapping of floats).
std::int64_t ulps(float a, float b) {
  auto key = [](float v) {
    const std::int64_t i = static_cast<std::int32_t>(bits(v));
    return i < 0 ? std::int64_t{INT32_MIN} - i : i;
  };
  const std::int64_t d = key(a) - key(b);
  return d < 0 ? -d : d;
}

int compare(const char* path, double rtol, double atol) {
  std::FILE* f = std::fopen(path, "r");
  if (f == nullptr) {
    std::fprintf(stderr, "fp_probe: error: cannot read %s\n", path);
    return 2;
  }
  std::map<std::string, std::vector<float>> ref;
  char name[64];
  int index = 0;
  unsigned hex = 0;
  while (std::fscanf(f, "%63s %d %x", name, &index, &hex) == 3) ref[name].push_back(from_bits(hex));
  std::fclose(f);
  int failures = 0;
  std::printf("%-8s %7s %10s %9s %12s\n", "kernel", "values", "identical", "max_ulp", "max_rel");
  for (const auto& [kernel, mine] : compute()) {
    const std::vector<float>& theirs = ref[kernel];
    if (theirs.size() != mine.size()) {
      std::printf("%-8s size mismatch: %zu here, %zu in %s\n", kernel.c_str(), mine.size(),
                  theirs.size(), path);
      ++failures;
      continue;
    }
    std::size_t same = 0;
    std::int64_t max_ulp = 0;
    double max_rel = 0.0;
    for (std::size_t i = 0; i < mine.size(); ++i) {
      const double a = mine[i], b = theirs[i];
      if (bits(mine[i]) == bits(theirs[i])) ++same;
      max_ulp = std::max(max_ulp, ulps(mine[i], theirs[i]));
      const double diff = std::fabs(a - b);
      if (b != 0.0) max_rel = std::max(max_rel, diff / std::fabs(b));
      if (!(diff <= atol + rtol * std::fabs(b))) ++failures;
    }
    std::printf("%-8s %7zu %10zu %9" PRId64 " %12.3g\n", kernel.c_str(), mine.size(), same, max_ulp,
                max_rel);
  }
  if (failures > 0)
    std::printf("fp_probe: %d values outside rtol %g, atol %g\n", failures, rtol, atol);
  return failures > 0 ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--compare") == 0) {
    const double rtol = argc >= 4 ? std::atof(argv[3]) : 1e-4;
    const double atol = argc >= 5 ? std::atof(argv[4]) : 1e-5;
    return compare(argv[2], rtol, atol);
  }
  if (argc != 1) {
    std::fprintf(stderr, "usage: fp_probe [--compare REF [RTOL [ATOL]]]\n");
    return 2;
  }
  for (const auto& [kernel, values] : compute()) {
    for (std::size_t i = 0; i < values.size(); ++i)
      std::printf("%s %zu %08x\n", kernel.c_str(), i, static_cast<unsigned>(bits(values[i])));
  }
  return 0;
}
