// Geodesy: WGS84 <-> field east/north, checked against the ellipsoid's radii of curvature
// (meridian M and prime vertical N, e.g. Torge & Mueller, Geodesy, section 4.1), which are
// independent of GeographicLib.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "hitch/vio/geodesy.hpp"

namespace hitch::vio {
namespace {

constexpr double kA = 6378137.0;            // WGS84 semi-major axis, m
constexpr double kF = 1.0 / 298.257223563;  // WGS84 flattening
constexpr double kE2 = kF * (2.0 - kF);     // first eccentricity squared
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double meridian_radius_m(double lat_deg) {
  const double s = std::sin(lat_deg * kDegToRad);
  return kA * (1.0 - kE2) / std::pow(1.0 - kE2 * s * s, 1.5);
}
double prime_vertical_radius_m(double lat_deg) {
  const double s = std::sin(lat_deg * kDegToRad);
  return kA / std::sqrt(1.0 - kE2 * s * s);
}

TEST(Geodesy, SmallOffsetsAtTheEquator) {
  const FieldFrame frame(GeodeticPoint{0.0, 0.0, 0.0});
  // 1e-5 deg of latitude is M(0) * 1e-5 deg = 1.10574 m north (1.1132 m is the equatorial
  // length of 1e-5 deg of LONGITUDE, a * 1e-5 deg, checked below).
  const auto north = frame.to_east_north(1e-5, 0.0);
  ASSERT_TRUE(north);
  EXPECT_NEAR(north->north_m, meridian_radius_m(0.0) * 1e-5 * kDegToRad, 1e-6);
  EXPECT_NEAR(north->north_m, 1.10574, 1e-5);
  EXPECT_NEAR(north->east_m, 0.0, 1e-9);

  const auto east = frame.to_east_north(0.0, 1e-5);
  ASSERT_TRUE(east);
  EXPECT_NEAR(east->east_m, kA * 1e-5 * kDegToRad, 1e-6);
  EXPECT_NEAR(east->east_m, 1.11319, 1e-5);
  EXPECT_NEAR(east->north_m, 0.0, 1e-9);
}

TEST(Geodesy, SmallOffsetsAtAFieldInGermany) {
  const GeodeticPoint origin{48.7758, 9.1829, 250.0};
  const FieldFrame frame(origin);
  const double dlat = 2e-5;
  const double dlon = -3e-5;
  const auto p = frame.to_east_north(origin.latitude_deg + dlat, origin.longitude_deg + dlon);
  ASSERT_TRUE(p);
  const double mid = origin.latitude_deg + dlat / 2;
  const double h = origin.height_m;
  EXPECT_NEAR(p->north_m, (meridian_radius_m(mid) + h) * dlat * kDegToRad, 2e-6);
  EXPECT_NEAR(p->east_m,
              (prime_vertical_radius_m(origin.latitude_deg) + h) *
                  std::cos(origin.latitude_deg * kDegToRad) * dlon * kDegToRad,
              2e-6);
  const auto at_origin = frame.to_east_north(origin.latitude_deg, origin.longitude_deg);
  ASSERT_TRUE(at_origin);
  EXPECT_NEAR(at_origin->east_m, 0.0, 1e-9);
  EXPECT_NEAR(at_origin->north_m, 0.0, 1e-9);
}

TEST(Geodesy, RoundTripsToAMicrometre) {
  for (const GeodeticPoint origin :
       {GeodeticPoint{0.0, 0.0, 0.0}, GeodeticPoint{48.7758, 9.1829, 250.0},
        GeodeticPoint{-33.9, 151.2, 40.0}, GeodeticPoint{64.1, -21.9, 0.0},
        GeodeticPoint{10.0, 179.999, 5.0}}) {
    const FieldFrame frame(origin);
    for (double east = -3000.0; east <= 3000.0; east += 750.0) {
      for (double north = -3000.0; north <= 3000.0; north += 600.0) {
        const auto geo = frame.to_geodetic(EastNorth{east, north});
        ASSERT_TRUE(geo);
        EXPECT_DOUBLE_EQ(geo->height_m, origin.height_m);
        const auto back = frame.to_east_north(geo->latitude_deg, geo->longitude_deg);
        ASSERT_TRUE(back);
        EXPECT_NEAR(back->east_m, east, 1e-6) << origin.latitude_deg << " " << north;
        EXPECT_NEAR(back->north_m, north, 1e-6) << origin.latitude_deg << " " << east;
      }
    }
    // And the other way: geodetic -> plane -> geodetic, compared in metres.
    const double lat = origin.latitude_deg + 0.013;
    const double lon = origin.longitude_deg - 0.017;
    const auto en = frame.to_east_north(lat, lon);
    ASSERT_TRUE(en);
    const auto geo = frame.to_geodetic(*en);
    ASSERT_TRUE(geo);
    EXPECT_NEAR((geo->latitude_deg - lat) * kDegToRad * meridian_radius_m(lat), 0.0, 1e-6);
    EXPECT_NEAR((geo->longitude_deg - lon) * kDegToRad * prime_vertical_radius_m(lat) *
                    std::cos(lat * kDegToRad),
                0.0, 1e-6);
  }
}

TEST(Geodesy, ValidatesTheOrigin) {
  EXPECT_THROW(FieldFrame(GeodeticPoint{kNaN, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(FieldFrame(GeodeticPoint{0.0, kNaN, 0.0}), std::invalid_argument);
  EXPECT_THROW(FieldFrame(GeodeticPoint{0.0, 0.0, kNaN}), std::invalid_argument);
  EXPECT_THROW(FieldFrame(GeodeticPoint{90.0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(FieldFrame(GeodeticPoint{-89.95, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(FieldFrame(GeodeticPoint{0.0, 180.5, 0.0}), std::invalid_argument);
  EXPECT_THROW(FieldFrame(GeodeticPoint{0.0, 0.0, 2e5}), std::invalid_argument);
  EXPECT_NO_THROW(FieldFrame(GeodeticPoint{89.0, -180.0, -100.0}));
}

TEST(Geodesy, RejectsBadPoints) {
  FieldFrame frame(GeodeticPoint{48.0, 9.0, 0.0});
  EXPECT_FALSE(frame.to_east_north(kNaN, 9.0));
  EXPECT_FALSE(frame.to_east_north(48.0, std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(frame.to_east_north(90.5, 9.0));
  EXPECT_FALSE(frame.to_east_north(48.0, -181.0));
  EXPECT_FALSE(frame.to_geodetic(EastNorth{kNaN, 0.0}));
  EXPECT_FALSE(frame.to_geodetic(EastNorth{2e6, 0.0}));
  // Moving keeps the origin.
  FieldFrame moved = std::move(frame);
  EXPECT_DOUBLE_EQ(moved.origin().latitude_deg, 48.0);
  EXPECT_TRUE(moved.to_east_north(48.001, 9.001));
}

}  // namespace
}  // namespace hitch::vio
