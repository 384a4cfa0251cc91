#include <gtest/gtest.h>

#include <complex>
#include <cstdint>
#include <random>
#include <vector>

#include "fmcwtrack/io/dca1000.hpp"

namespace fmcwtrack {
namespace {

TEST(Dca1000, RoundTripIsExact) {
  const CubeShape shape{8, 4, 16};
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> dist(-32768, 32767);
  std::vector<std::complex<float>> cube(shape.size());
  for (auto& c : cube) c = {static_cast<float>(dist(rng)), static_cast<float>(dist(rng))};
  for (bool swap : {false, true}) {
    std::vector<std::int16_t> raw(shape.size() * 2);
    ASSERT_TRUE(encode_dca1000_frame(cube.data(), cube.size(), shape, swap, raw.data(), raw.size())
                    .is_ok());
    std::vector<std::complex<float>> back(shape.size());
    ASSERT_TRUE(decode_dca1000_frame(raw.data(), raw.size(), shape, swap, back.data(), back.size())
                    .is_ok());
    EXPECT_EQ(back, cube);
  }
}

TEST(Dca1000, LaneLayoutIsIIQQ) {
  const CubeShape shape{1, 1, 4};
  const std::int16_t raw[8] = {1, 2, 10, 20, 3, 4, 30, 40};
  std::complex<float> cube[4];
  ASSERT_TRUE(decode_dca1000_frame(raw, 8, shape, false, cube, 4).is_ok());
  EXPECT_EQ(cube[0], std::complex<float>(1, 10));
  EXPECT_EQ(cube[1], std::complex<float>(2, 20));
  EXPECT_EQ(cube[2], std::complex<float>(3, 30));
  EXPECT_EQ(cube[3], std::complex<float>(4, 40));
  ASSERT_TRUE(decode_dca1000_frame(raw, 8, shape, true, cube, 4).is_ok());
  EXPECT_EQ(cube[0], std::complex<float>(10, 1));
  EXPECT_EQ(cube[3], std::complex<float>(40, 4));
}

TEST(Dca1000, ShortBuffersAreErrorsNotOverruns) {
  const CubeShape shape{2, 2, 4};
  std::vector<std::int16_t> raw(shape.size() * 2 - 1);
  std::vector<std::complex<float>> cube(shape.size());
  EXPECT_EQ(
      decode_dca1000_frame(raw.data(), raw.size(), shape, false, cube.data(), cube.size()).code(),
      StatusCode::kIoError);
  const CubeShape odd{1, 1, 3};
  EXPECT_EQ(
      decode_dca1000_frame(raw.data(), raw.size(), odd, false, cube.data(), cube.size()).code(),
      StatusCode::kInvalidArgument);
}

TEST(Dca1000, EncodeSaturatesAndRounds) {
  const CubeShape shape{1, 1, 2};
  const std::complex<float> cube[2] = {{1e6f, -1e6f}, {1.6f, -2.4f}};
  std::int16_t raw[4];
  ASSERT_TRUE(encode_dca1000_frame(cube, 2, shape, false, raw, 4).is_ok());
  EXPECT_EQ(raw[0], 32767);
  EXPECT_EQ(raw[2], -32768);
  EXPECT_EQ(raw[1], 2);
  EXPECT_EQ(raw[3], -2);
}

// Regression test for the input found by tools/fuzz (tests/fuzz/fuzz_dca1000.cpp): a shape of
// 2^30 x 2^30 x 2^30 made shape.size() wrap to 0, so decode returned OK for a frame it never read.
TEST(Dca1000FuzzRegression, ShapeWhoseSizeWrapsIsRejected) {
  const CubeShape huge{1 << 30, 1 << 30, 1 << 30};
  std::vector<std::int16_t> raw(128);
  std::vector<std::complex<float>> cube(64);
  const Status d =
      decode_dca1000_frame(raw.data(), raw.size(), huge, false, cube.data(), cube.size());
  EXPECT_EQ(d.code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(d.field(), "shape");
  const Status e =
      encode_dca1000_frame(cube.data(), cube.size(), huge, false, raw.data(), raw.size());
  EXPECT_EQ(e.code(), StatusCode::kInvalidArgument);
  // Large but representable shapes are still judged by the buffer sizes.
  const CubeShape big{1 << 12, 4, 1 << 10};  // 2^24 samples: representable with a 32-bit size_t
  EXPECT_EQ(
      decode_dca1000_frame(raw.data(), raw.size(), big, false, cube.data(), cube.size()).code(),
      StatusCode::kIoError);
  // 2^32 samples wrap a 32-bit size_t (the MCU; run by tools/cross armhf), not a 64-bit one.
  const CubeShape wraps32{1 << 20, 4, 1 << 10};
  const StatusCode expected =
      sizeof(std::size_t) == 4 ? StatusCode::kInvalidArgument : StatusCode::kIoError;
  EXPECT_EQ(
      decode_dca1000_frame(raw.data(), raw.size(), wraps32, false, cube.data(), cube.size()).code(),
      expected);
}

}  // namespace
}  // namespace fmcwtrack
