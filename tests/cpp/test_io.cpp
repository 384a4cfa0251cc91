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

}  // namespace
}  // namespace fmcwtrack
