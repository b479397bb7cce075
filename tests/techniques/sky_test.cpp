// Time of day against solar geometry worked by hand.
#include <squall/techniques/sky.h>

#include <squall/rhi/types.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

using squall::techniques::sunSky;

// At the March equinox (day 81: Cooper gives a declination of -0.1 degrees) the noon sun stands 90 - latitude degrees high, due
// south in the northern hemisphere, and rises due east at 06:00.
TEST(Sky, EquinoxNoonElevationIsNinetyMinusLatitude) {
  const auto s = sunSky(12.0f, 25.0f, 81);
  EXPECT_NEAR(s.sunElevationDegrees, 65.0f, 0.5f);
  EXPECT_GT(s.sunDirection.z, 0.0f);  // +z is south
  EXPECT_NEAR(s.sunDirection.x, 0.0f, 1e-5f);
  EXPECT_NEAR(glm::length(s.sunDirection), 1.0f, 1e-5f);
}

TEST(Sky, EquinoxSunriseIsDueEastAtSix) {
  const auto s = sunSky(6.0f, 40.0f, 81);
  EXPECT_NEAR(s.sunElevationDegrees, 0.0f, 0.5f);
  EXPECT_NEAR(s.sunDirection.x, 1.0f, 0.01f);
}

// Summer solstice at the tropic of Cancer: the sun is at the zenith at noon.
TEST(Sky, SolsticeZenithAtTropic) {
  const auto s = sunSky(12.0f, 23.44f, 172);
  EXPECT_NEAR(s.sunElevationDegrees, 90.0f, 0.3f);
  EXPECT_NEAR(s.sunIlluminance.b / s.sunIlluminance.r, std::exp(-(0.265f - 0.0464f)), 0.02f);
}

TEST(Sky, LowSunIsRedderAndDimmerThanHighSun) {
  const auto noon = sunSky(12.0f, 18.0f, 172), dusk = sunSky(18.3f, 18.0f, 172);
  ASSERT_GT(dusk.sunElevationDegrees, 0.0f);
  ASSERT_LT(dusk.sunElevationDegrees, 10.0f);
  EXPECT_LT(dusk.sunLuminance, noon.sunLuminance);
  EXPECT_LT(dusk.sunIlluminance.b / dusk.sunIlluminance.r, noon.sunIlluminance.b / noon.sunIlluminance.r);
  EXPECT_LT(dusk.skyLuminance, noon.skyLuminance);
}

TEST(Sky, NightHasNoSunAndADimSky) {
  const auto s = sunSky(0.0f, 18.0f, 172);
  EXPECT_LT(s.sunElevationDegrees, -20.0f);
  EXPECT_EQ(s.sunLuminance, 0.0f);
  EXPECT_GT(s.skyLuminance, 0.0f);
  EXPECT_LT(s.skyLuminance, sunSky(12.0f, 18.0f, 172).skyLuminance * 0.2f);
}

TEST(Sky, OutOfRangeArgumentsNameThemselves) {
  EXPECT_THROW(
      try { sunSky(24.5f, 0, 1); } catch (const squall::Error& e) {
        EXPECT_NE(std::string(e.what()).find("time of day"), std::string::npos);
        throw;
      },
      squall::Error);
  EXPECT_THROW(sunSky(12, 91, 1), squall::Error);
  EXPECT_THROW(sunSky(12, 0, 0), squall::Error);
  EXPECT_THROW(sunSky(std::nanf(""), 0, 1), squall::Error);
}
