// Shared by every libFuzzer target. A target file (tests/fuzz/fuzz_<name>.cpp) does three things:
//
//   #include "fuzz_support.hpp"
//   void fuzz_seeds(fmcwtrack::fuzz::SeedWriter& out) { out.add("name", bytes, size); ... }
//   extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { ... }
//
// tools/fuzz runs the binary once with FMCWTRACK_FUZZ_WRITE_SEEDS=<dir> to create the seed
// corpus (so no binary seed is committed), then fuzzes. A contract violation that is not a
// memory error (a result that breaks the API's promise) is reported with FUZZ_CHECK, which
// aborts so libFuzzer saves the input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>

#include "fmcwtrack/core/assert.hpp"

namespace fmcwtrack::fuzz {

class SeedWriter {
 public:
  explicit SeedWriter(std::string dir) : dir_(std::move(dir)) {}
  void add(const char* name, const void* data, std::size_t size) {
    const std::string path = dir_ + "/seed-" + name;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr || std::fwrite(data, 1, size, f) != size) {
      std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
      std::exit(1);
    }
    std::fclose(f);
    ++count_;
  }
  void add(const char* name, const std::string& bytes) { add(name, bytes.data(), bytes.size()); }
  int count() const { return count_; }

 private:
  std::string dir_;
  int count_ = 0;
};

// Little-endian reader over the fuzz input; reads past the end yield zeros.
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  T take() {
    T v{};
    unsigned char bytes[sizeof(T)] = {};
    for (std::size_t i = 0; i < sizeof(T) && pos_ < size_; ++i) bytes[i] = data_[pos_++];
    std::memcpy(&v, bytes, sizeof(T));
    return v;
  }
  const std::uint8_t* rest() const { return data_ + pos_; }
  std::size_t rest_size() const { return size_ - pos_; }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

}  // namespace fmcwtrack::fuzz

// Defined by each target.
void fuzz_seeds(fmcwtrack::fuzz::SeedWriter& out);

#define FUZZ_CHECK(cond)                                                                  \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "FUZZ_CHECK failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      std::abort();                                                                       \
    }                                                                                     \
  } while (0)

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  if (const char* dir = std::getenv("FMCWTRACK_FUZZ_WRITE_SEEDS")) {
    fmcwtrack::fuzz::SeedWriter out(dir);
    fuzz_seeds(out);
    std::printf("fuzz: wrote %d seeds to %s\n", out.count(), dir);
    std::exit(0);
  }
  return 0;
}
