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

// Rayleigh optical depth of the whole standard atmosphere at sea level, the fit of Hansen & Travis
// (1974, "Light scattering in planetary atmospheres", Space Sci. Rev. 16), as surveyed by
// Bodhaine et al. (1999, "On Rayleigh optical depth calculations", J. Atmos. Oceanic Technol. 16):
// tau(lambda) = 0.008569 lambda^-4 (1 + 0.0113 lambda^-2 + 0.00013 lambda^-4), lambda in um.
// (An independent source: the sky takes its optical depths from Bruneton & Neyret's scattering
// coefficients times an 8 km scale height.)
double rayleighDepth(double um) {
  const double l2 = 1 / (um * um);
  return 0.008569 * l2 * l2 * (1 + 0.0113 * l2 + 0.00013 * l2 * l2);
}

// Summer solstice at the tropic of Cancer: the sun is at the zenith at noon, and its light
// crosses one air mass, so blue over red is exp(-(tau_blue - tau_red)) (aerosol extinction is
// grey and cancels), with the channels at 440 and 680 nm: 0.817. The two published models
// differ by 0.013 in this ratio (the sky's coefficients give 0.804); 0.02 allows either, and
// fails blue extinguished like red (1.0), or at twice the rate (0.67), or two air masses (0.67).
TEST(Sky, SolsticeZenithAtTropic) {
  const auto s = sunSky(12.0f, 23.44f, 172);
  EXPECT_NEAR(s.sunElevationDegrees, 90.0f, 0.3f);
  EXPECT_NEAR(s.sunIlluminance.b / s.sunIlluminance.r, std::exp(-(rayleighDepth(0.44) - rayleighDepth(0.68))), 0.02);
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
