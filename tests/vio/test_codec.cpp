// Codec tests: J1939 identifiers, ISO 11783-7 guidance, NMEA 2000 position, proprietary frames.
// Hand-computed byte layouts come from the tables in the headers (sources cited there); CRC
// values were computed with an independent CRC-8/SAE-J1850 implementation.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "hitch/vio/e2e.hpp"
#include "hitch/vio/guidance.hpp"
#include "hitch/vio/j1939.hpp"
#include "hitch/vio/position.hpp"
#include "hitch/vio/proprietary.hpp"

namespace hitch::vio {
namespace {

using Bytes = std::array<std::uint8_t, 8>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const BusAddresses kAddr{};

// ---------------------------------------------------------------- J1939 identifiers

// Compile-time checks: the functions are constexpr.
static_assert(*encode_id({3, 0xF004, kGlobalAddress, 0x00}) == 0x0CF00400);  // EEC1
static_assert(decode_id(0x18EAFFF9).pgn == 0xEA00);                          // Request
static_assert(!encode_id({8, 0xF004, kGlobalAddress, 0x00}));                // priority > 7

TEST(J1939Id, StandardExamples) {
  // EEC1, PGN 61444, priority 3, engine SA 0: the classic J1939-71 example id.
  EXPECT_EQ(*encode_id({3, 61444, kGlobalAddress, 0x00}), 0x0CF00400u);
  // Request (PGN 59904, PDU1) to global from SA 0xF9, priority 6.
  EXPECT_EQ(*encode_id({6, 59904, 0xFF, 0xF9}), 0x18EAFFF9u);
  // Address claimed (PGN 60928) to global from SA 0x80.
  EXPECT_EQ(*encode_id({6, 60928, 0xFF, 0x80}), 0x18EEFF80u);
  // TSC1 (PGN 0, PDU1) from SA 0x0B to the engine (DA 0), priority 3.
  EXPECT_EQ(*encode_id({3, 0, 0x00, 0x0B}), 0x0C00000Bu);
  // NMEA 2000 Position Rapid Update (DP = 1), priority 2, SA 0x1C.
  EXPECT_EQ(*encode_id({2, 129025, 0xFF, 0x1C}), 0x09F8011Cu);
}

TEST(J1939Id, Pdu1CarriesTheDestination) {
  const std::uint32_t id = *encode_id({3, pgn::kGuidanceSystemCommand, 0x13, 0x80});
  EXPECT_EQ(id, 0x0CAD1380u);
  const J1939Id back = decode_id(id);
  EXPECT_EQ(back.priority, 3);
  EXPECT_EQ(back.pgn, 0xAD00u);
  EXPECT_EQ(back.destination_address, 0x13);
  EXPECT_EQ(back.source_address, 0x80);
  EXPECT_TRUE(is_pdu1(0xAD00));
  EXPECT_TRUE(is_pdu1(0xEF00));  // PF 239 is the last PDU1 format
  EXPECT_FALSE(is_pdu1(0xF000));
}

TEST(J1939Id, Pdu2IgnoresTheDestination) {
  const std::uint32_t id = *encode_id({6, 0xFEF1, 0x42, 0x00});  // CCVS: DA must not leak in
  EXPECT_EQ(id, 0x18FEF100u);
  const J1939Id back = decode_id(id);
  EXPECT_EQ(back.pgn, 0xFEF1u);
  EXPECT_EQ(back.destination_address, kGlobalAddress);
}

TEST(J1939Id, RejectsUnrepresentableFields) {
  EXPECT_FALSE(encode_id({8, 0xFEF1, 0xFF, 0}));
  EXPECT_FALSE(encode_id({3, 0x40000, 0xFF, 0}));  // 19-bit PGN
  EXPECT_FALSE(encode_id({3, 0xAD13, 0xFF, 0}));   // PDU1 PGN with a low byte
}

TEST(J1939Id, RoundTripsOverManyFields) {
  for (std::uint8_t prio = 0; prio <= 7; ++prio) {
    for (std::uint32_t pgn : {0x0u, 0xAC00u, 0xEF00u, 0xF004u, 0xFF53u, 0x1F801u, 0x3FF00u}) {
      for (int sa_int : {0x00, 0x80, 0xFE}) {
        const auto sa = static_cast<std::uint8_t>(sa_int);
        const J1939Id in{prio, pgn, static_cast<std::uint8_t>(is_pdu1(pgn) ? 0x21 : 0xFF), sa};
        const auto id = encode_id(in);
        ASSERT_TRUE(id);
        EXPECT_LE(*id, kMaxExtendedId);
        EXPECT_EQ(decode_id(*id), in);
      }
    }
  }
}

// ---------------------------------------------------------------- guidance (ISO 11783-7)

TEST(CodecGuidance, CommandByteLayout) {
  const EncodeResult r =
      encode(GuidanceSystemCommand{0.0, CurvatureCommandStatus::kIntendedToSteer}, 0x80, 0x13);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.frame.id, 0x0CAD1380u);
  EXPECT_TRUE(r.frame.extended);
  EXPECT_EQ(r.frame.dlc, 8);
  // Zero curvature: raw (0 + 8032) / 0.25 = 32128 = 0x7D80; status 1 with reserved bits 1.
  EXPECT_EQ(r.frame.data, (Bytes{0x80, 0x7D, 0xFD, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));

  // +0.01 1/m (left, hitch sign) is -10 km^-1 on the wire: raw 32088 = 0x7D58.
  const EncodeResult left =
      encode(GuidanceSystemCommand{0.01, CurvatureCommandStatus::kNotIntendedToSteer}, 0x80, 0x13);
  ASSERT_TRUE(left.ok());
  EXPECT_EQ(left.frame.data, (Bytes{0x58, 0x7D, 0xFC, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
}

TEST(CodecGuidance, CommandRoundTripsAcrossTheRange) {
  std::vector<double> values{kMinGuidanceCurvaturePerM,
                             -1.0,
                             -0.1,
                             -0.00025,
                             0.0,
                             0.000124,
                             0.00025,
                             0.1,
                             0.2,
                             1.0,
                             8.03175,
                             kMaxGuidanceCurvaturePerM};
  for (int i = -1000; i <= 1000; ++i) values.push_back(i * 0.0003217);
  for (double k : values) {
    for (auto status :
         {CurvatureCommandStatus::kNotIntendedToSteer, CurvatureCommandStatus::kIntendedToSteer,
          CurvatureCommandStatus::kError, CurvatureCommandStatus::kNotAvailable}) {
      const EncodeResult r =
          encode(GuidanceSystemCommand{k, status}, kAddr.controller, kAddr.tractor_steering);
      ASSERT_TRUE(r.ok()) << k;
      const auto d = decode_guidance_system_command(r.frame);
      ASSERT_TRUE(d.ok()) << to_string(d.error);
      ASSERT_TRUE(d.message.curvature_per_m);
      EXPECT_NEAR(*d.message.curvature_per_m, k, kGuidanceCurvatureStepPerM / 2 + 1e-12) << k;
      EXPECT_EQ(d.message.status, status);
      EXPECT_EQ(d.id.source_address, kAddr.controller);
      EXPECT_EQ(d.id.destination_address, kAddr.tractor_steering);
    }
  }
}

TEST(CodecGuidance, CommandRejectsNonFiniteAndOutOfRange) {
  for (double k : {kNaN, kInf, -kInf}) {
    const EncodeResult r = encode(GuidanceSystemCommand{k, {}}, 0x80, 0x13);
    EXPECT_EQ(r.error, CodecError::kNotFinite);
    EXPECT_EQ(r.frame.dlc, 0);  // no frame to send
  }
  // The range is asymmetric after the sign flip: +8.032 (left) is raw 0, -8.032 does not exist.
  for (double k : {8.0324, -8.032, -8.0319, 1e300, -1e300}) {
    EXPECT_EQ(encode(GuidanceSystemCommand{k, {}}, 0x80, 0x13).error, CodecError::kOutOfRange) << k;
  }
  GuidanceSystemCommand bad_status{0.0, static_cast<CurvatureCommandStatus>(4)};
  EXPECT_EQ(encode(bad_status, 0x80, 0x13).error, CodecError::kInvalidEnum);
}

TEST(CodecGuidance, NotAvailableCurvature) {
  const EncodeResult r = encode(GuidanceSystemCommand{std::nullopt, {}}, 0x80, 0x13);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.frame.data[0], 0xFF);
  EXPECT_EQ(r.frame.data[1], 0xFF);
  CanFrame f = r.frame;
  for (unsigned raw : {0xFAFFu, 0xFB00u, 0xFE00u, 0xFFFFu}) {
    f.data[0] = static_cast<std::uint8_t>(raw);
    f.data[1] = static_cast<std::uint8_t>(raw >> 8);
    const auto d = decode_guidance_system_command(f);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d.message.curvature_per_m.has_value(), raw == 0xFAFF) << raw;
  }
}

TEST(CodecGuidance, MachineInfoByteLayout) {
  GuidanceMachineInfo info;
  info.estimated_curvature_per_m = -0.02;  // right turn: +20 km^-1, raw 32208 = 0x7DD0
  info.mechanical_lockout = MechanicalLockout::kNotActive;
  info.steering_readiness = SteeringReadiness::kReady;
  info.steering_input_position = SteeringInputPosition::kCorrect;
  info.request_reset = RequestReset::kNotRequired;
  info.limit_status = GuidanceLimitStatus::kNotLimited;
  info.exit_reason_code = 0;
  info.remote_engage_switch = RemoteEngageSwitch::kOff;
  const EncodeResult r = encode(info, 0x13, kGlobalAddress);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.frame.id, 0x0CACFF13u);
  EXPECT_EQ(r.frame.data, (Bytes{0xD0, 0x7D, 0x14, 0x1F, 0x00, 0xFF, 0xFF, 0xFF}));

  info.mechanical_lockout = MechanicalLockout::kActive;
  info.request_reset = RequestReset::kRequired;
  info.limit_status = GuidanceLimitStatus::kNonRecoverableFault;
  info.exit_reason_code = 3;
  info.remote_engage_switch = RemoteEngageSwitch::kNA;
  const EncodeResult r2 = encode(info, 0x13, kGlobalAddress);
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2.frame.data[2], 0x55);  // 01 01 01 01
  EXPECT_EQ(r2.frame.data[3], 0xDF);  // 110 11111
  EXPECT_EQ(r2.frame.data[4], 0xC3);  // 11 000011
}

TEST(CodecGuidance, MachineInfoRoundTripsEveryField) {
  for (unsigned v = 0; v < 256; ++v) {
    GuidanceMachineInfo info;
    info.estimated_curvature_per_m = (static_cast<double>(v) - 128.0) * 0.0123;
    info.mechanical_lockout = static_cast<MechanicalLockout>(v & 3u);
    info.steering_readiness = static_cast<SteeringReadiness>((v >> 2) & 3u);
    info.steering_input_position = static_cast<SteeringInputPosition>((v >> 4) & 3u);
    info.request_reset = static_cast<RequestReset>((v >> 6) & 3u);
    info.limit_status = static_cast<GuidanceLimitStatus>(v & 7u);
    info.exit_reason_code = static_cast<std::uint8_t>(v & 63u);
    info.remote_engage_switch = static_cast<RemoteEngageSwitch>((v >> 3) & 3u);
    const EncodeResult r = encode(info, kAddr.tractor_steering, kAddr.controller);
    ASSERT_TRUE(r.ok());
    const auto d = decode_guidance_machine_info(r.frame);
    ASSERT_TRUE(d.ok());
    const GuidanceMachineInfo& m = d.message;
    EXPECT_NEAR(*m.estimated_curvature_per_m, *info.estimated_curvature_per_m, 0.000125 + 1e-12);
    EXPECT_EQ(m.mechanical_lockout, info.mechanical_lockout);
    EXPECT_EQ(m.steering_readiness, info.steering_readiness);
    EXPECT_EQ(m.steering_input_position, info.steering_input_position);
    EXPECT_EQ(m.request_reset, info.request_reset);
    EXPECT_EQ(m.limit_status, info.limit_status);
    EXPECT_EQ(m.exit_reason_code, info.exit_reason_code);
    EXPECT_EQ(m.remote_engage_switch, info.remote_engage_switch);
  }
}

TEST(CodecGuidance, MachineInfoRejectsBadInput) {
  GuidanceMachineInfo info;
  info.estimated_curvature_per_m = kNaN;
  EXPECT_EQ(encode(info, 0x13, 0xFF).error, CodecError::kNotFinite);
  info.estimated_curvature_per_m = 9.0;
  EXPECT_EQ(encode(info, 0x13, 0xFF).error, CodecError::kOutOfRange);
  info.estimated_curvature_per_m = std::nullopt;
  info.exit_reason_code = 64;
  EXPECT_EQ(encode(info, 0x13, 0xFF).error, CodecError::kInvalidEnum);
  info.exit_reason_code = 0;
  info.limit_status = static_cast<GuidanceLimitStatus>(8);
  EXPECT_EQ(encode(info, 0x13, 0xFF).error, CodecError::kInvalidEnum);
}

TEST(CodecGuidance, SteeringCurvatureHelpers) {
  const double wheelbase_m = 2.8;
  EXPECT_DOUBLE_EQ(curvature_per_m_from_steer(0.3, wheelbase_m), std::tan(0.3) / wheelbase_m);
  EXPECT_LT(curvature_per_m_from_steer(-0.2, wheelbase_m), 0.0);  // right turn
  for (double delta = -1.2; delta <= 1.2; delta += 0.05) {
    EXPECT_NEAR(
        steer_rad_from_curvature(curvature_per_m_from_steer(delta, wheelbase_m), wheelbase_m),
        delta, 1e-12);
  }
  EXPECT_TRUE(std::isnan(curvature_per_m_from_steer(kNaN, wheelbase_m)));
  EXPECT_TRUE(std::isnan(curvature_per_m_from_steer(std::numbers::pi / 2, wheelbase_m)));
  EXPECT_TRUE(std::isnan(curvature_per_m_from_steer(0.1, 0.0)));
  EXPECT_TRUE(std::isnan(steer_rad_from_curvature(0.1, -1.0)));
  EXPECT_TRUE(std::isnan(steer_rad_from_curvature(kInf, wheelbase_m)));
  // The NaN a bad helper input gives never reaches a frame.
  EXPECT_FALSE(
      encode(GuidanceSystemCommand{curvature_per_m_from_steer(kNaN, 2.8), {}}, 0x80, 0x13).ok());
}

TEST(CodecGuidance, DecoderChecksTheFrame) {
  CanFrame f = encode(GuidanceSystemCommand{}, 0x80, 0x13).frame;
  CanFrame g = f;
  g.extended = false;
  EXPECT_EQ(decode_guidance_system_command(g).error, CodecError::kNotExtended);
  g = f;
  g.remote = true;
  EXPECT_EQ(decode_guidance_system_command(g).error, CodecError::kRemoteFrame);
  g = f;
  g.dlc = 7;
  EXPECT_EQ(decode_guidance_system_command(g).error, CodecError::kWrongLength);
  EXPECT_EQ(decode_guidance_machine_info(f).error, CodecError::kWrongPgn);
  EXPECT_EQ(decode_position_rapid_update(f).error, CodecError::kWrongPgn);
}

// ---------------------------------------------------------------- NMEA 2000 position

TEST(CodecPosition, ByteLayout) {
  const EncodeResult r = encode(PositionRapidUpdate{48.1234567, -11.5}, kAddr.tractor_gnss);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.frame.id, 0x09F8011Cu);
  // 481234567 = 0x1CAF0E87, -115000000 = 0xF9253D40, both little-endian.
  EXPECT_EQ(r.frame.data, (Bytes{0x87, 0x0E, 0xAF, 0x1C, 0x40, 0x3D, 0x25, 0xF9}));
}

TEST(CodecPosition, RoundTripsIncludingLimits) {
  std::vector<PositionRapidUpdate> positions{
      {90.0, 180.0},        {-90.0, -180.0}, {0.0, 0.0},        {52.5200066, 13.4049540},
      {-33.8688197, 151.2}, {1e-7, -1e-7},   {45.00000005, 7.0}};
  for (int i = 0; i < 500; ++i) {
    positions.push_back({-89.9 + i * 0.3598765, -179.9 + i * 0.7193456});
  }
  for (const PositionRapidUpdate& p : positions) {
    for (std::uint8_t sa : {kAddr.tractor_gnss, kAddr.trailer_gnss}) {
      const EncodeResult r = encode(p, sa);
      ASSERT_TRUE(r.ok()) << p.latitude_deg << " " << p.longitude_deg;
      const auto d = decode_position_rapid_update(r.frame);
      ASSERT_TRUE(d.ok());
      EXPECT_NEAR(d.message.latitude_deg, p.latitude_deg, 0.5e-7 + 1e-12);
      EXPECT_NEAR(d.message.longitude_deg, p.longitude_deg, 0.5e-7 + 1e-12);
      EXPECT_EQ(d.id.source_address, sa);
    }
  }
}

TEST(CodecPosition, RejectsBadValues) {
  EXPECT_EQ(encode(PositionRapidUpdate{kNaN, 0.0}, 0x1C).error, CodecError::kNotFinite);
  EXPECT_EQ(encode(PositionRapidUpdate{0.0, kInf}, 0x1C).error, CodecError::kNotFinite);
  EXPECT_EQ(encode(PositionRapidUpdate{90.0001, 0.0}, 0x1C).error, CodecError::kOutOfRange);
  EXPECT_EQ(encode(PositionRapidUpdate{0.0, -180.0001}, 0x1C).error, CodecError::kOutOfRange);
  EXPECT_EQ(encode(PositionRapidUpdate{1e300, 0.0}, 0x1C).error, CodecError::kOutOfRange);

  CanFrame f = encode(PositionRapidUpdate{1.0, 2.0}, 0x1C).frame;
  CanFrame na = f;
  na.data = Bytes{0xFF, 0xFF, 0xFF, 0x7F, 0x00, 0x00, 0x00, 0x00};
  EXPECT_EQ(decode_position_rapid_update(na).error, CodecError::kNotAvailable);
  CanFrame far = f;
  far.data = Bytes{0x01, 0xE9, 0xA4, 0x35, 0x00, 0x00, 0x00, 0x00};  // 900000001
  EXPECT_EQ(decode_position_rapid_update(far).error, CodecError::kOutOfRange);
}

// ---------------------------------------------------------------- proprietary frames

TEST(CodecProprietary, TrailerCommandByteLayout) {
  const EncodeResult r =
      encode(TrailerSteeringCommand{0.1, TrailerSteerMode::kSteer, 5}, kAddr.controller);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.frame.id, 0x0CFF5080u);
  // 0.1 rad = raw 1000 = 0x03E8; mode 1 | reserved; counter 5 | reserved; CRC-8/SAE-J1850.
  EXPECT_EQ(r.frame.data, (Bytes{0xE8, 0x03, 0xFD, 0xFF, 0xFF, 0xFF, 0xF5, 0x36}));
}

TEST(CodecProprietary, HeartbeatByteLayout) {
  ControllerHeartbeat hb{ControllerState::kEngaged, ControlMode::kDistributed, 0x1234, 7, 0, 15};
  const EncodeResult r = encode(hb, kAddr.controller);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.frame.id, 0x0CFF5380u);
  EXPECT_EQ(r.frame.data, (Bytes{0x02, 0x03, 0x34, 0x12, 0x07, 0x00, 0xFF, 0x46}));
}

TEST(CodecProprietary, HeartbeatCarriesThePathCompleteReason) {
  // Standby after the end of the path: byte 5 is kReasonPathComplete (128), clear of the fault
  // codes 1..32 of a safe state.
  ControllerHeartbeat hb{
      ControllerState::kStandby, ControlMode::kCentralized, 0x0102, 0, kReasonPathComplete, 3};
  const EncodeResult r = encode(hb, kAddr.controller);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.frame.data, (Bytes{0x01, 0x01, 0x02, 0x01, 0x00, 0x80, 0xF3, 0x23}));
  const auto d = decode_controller_heartbeat(r.frame);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.message.safe_state_reason, kReasonPathComplete);
  EXPECT_EQ(d.message.state, ControllerState::kStandby);
}

std::vector<double> angle_cases() {
  std::vector<double> v{-kMaxProprietaryAngleRad, -1.0, -0.00005, 0.0, 0.00004999, 0.5,
                        kMaxProprietaryAngleRad};
  for (int i = -300; i <= 300; ++i) v.push_back(i * 0.005123);
  return v;
}

TEST(CodecProprietary, AnglesRoundTrip) {
  std::uint8_t counter = 0;
  for (double a : angle_cases()) {
    counter = static_cast<std::uint8_t>((counter + 1) & 15);
    const auto c = decode_trailer_steering_command(
        encode(TrailerSteeringCommand{a, TrailerSteerMode::kHold, counter}, 0x80).frame);
    ASSERT_TRUE(c.ok()) << a;
    EXPECT_NEAR(c.message.angle_rad, a, 0.00005 + 1e-12);
    EXPECT_EQ(c.message.mode, TrailerSteerMode::kHold);
    EXPECT_EQ(c.message.counter, counter);

    TrailerSteeringFeedback fb{a,
                               TrailerSteerMode::kSteer,
                               (counter & 1) != 0,
                               (counter & 2) != 0,
                               (counter & 4) != 0,
                               static_cast<std::uint8_t>(counter * 17),
                               counter};
    const auto f = decode_trailer_steering_feedback(encode(fb, 0x81).frame);
    ASSERT_TRUE(f.ok());
    EXPECT_NEAR(f.message.angle_rad, a, 0.00005 + 1e-12);
    EXPECT_EQ(f.message.mode, fb.mode);
    EXPECT_EQ(f.message.fault, fb.fault);
    EXPECT_EQ(f.message.manual_override, fb.manual_override);
    EXPECT_EQ(f.message.at_limit, fb.at_limit);
    EXPECT_EQ(f.message.fault_code, fb.fault_code);
    EXPECT_EQ(f.message.counter, counter);

    const auto t = decode_tractor_steering_angle(
        encode(TractorSteeringAngle{a, AngleSensorStatus::kNotCalibrated, counter}, 0x82).frame);
    ASSERT_TRUE(t.ok());
    EXPECT_NEAR(t.message.angle_rad, a, 0.00005 + 1e-12);
    EXPECT_EQ(t.message.status, AngleSensorStatus::kNotCalibrated);
    EXPECT_EQ(t.id.source_address, 0x82);
  }
}

TEST(CodecProprietary, HeartbeatRoundTrips) {
  for (unsigned i = 0; i < 200; ++i) {
    ControllerHeartbeat hb{static_cast<ControllerState>(i % 5), static_cast<ControlMode>(i % 4),
                           static_cast<std::uint16_t>(i * 331), static_cast<std::uint8_t>(i),
                           static_cast<std::uint8_t>(255 - i),  static_cast<std::uint8_t>(i % 16)};
    const auto d = decode_controller_heartbeat(encode(hb, 0x80).frame);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d.message.state, hb.state);
    EXPECT_EQ(d.message.mode, hb.mode);
    EXPECT_EQ(d.message.cycle_count, hb.cycle_count);
    EXPECT_EQ(d.message.e2e_error_count, hb.e2e_error_count);
    EXPECT_EQ(d.message.safe_state_reason, hb.safe_state_reason);
    EXPECT_EQ(d.message.counter, hb.counter);
  }
}

TEST(CodecProprietary, RejectsBadInput) {
  for (double a : {kNaN, kInf, -kInf}) {
    EXPECT_EQ(encode(TrailerSteeringCommand{a, TrailerSteerMode::kSteer, 0}, 0x80).error,
              CodecError::kNotFinite);
    EXPECT_EQ(encode(TrailerSteeringFeedback{a, {}, {}, {}, {}, 0, 0}, 0x81).error,
              CodecError::kNotFinite);
    EXPECT_EQ(encode(TractorSteeringAngle{a, {}, 0}, 0x82).error, CodecError::kNotFinite);
  }
  for (double a : {1.5709, -1.5709, 3.3, 1e300}) {
    EXPECT_EQ(encode(TrailerSteeringCommand{a, TrailerSteerMode::kSteer, 0}, 0x80).error,
              CodecError::kOutOfRange)
        << a;
  }
  EXPECT_EQ(encode(TrailerSteeringCommand{0.0, TrailerSteerMode::kSteer, 16}, 0x80).error,
            CodecError::kInvalidEnum);
  EXPECT_EQ(encode(TrailerSteeringCommand{0.0, static_cast<TrailerSteerMode>(4), 0}, 0x80).error,
            CodecError::kInvalidEnum);
  EXPECT_EQ(
      encode(ControllerHeartbeat{static_cast<ControllerState>(5), {}, 0, 0, 0, 0}, 0x80).error,
      CodecError::kInvalidEnum);
}

TEST(CodecProprietary, DecoderRejectsCorruptionAndOutOfRangeRaw) {
  const CanFrame good =
      encode(TrailerSteeringCommand{0.2, TrailerSteerMode::kSteer, 3}, 0x80).frame;
  for (int byte = 0; byte < 8; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      CanFrame f = good;
      f.data[byte] = static_cast<std::uint8_t>(f.data[byte] ^ (1u << bit));
      EXPECT_EQ(decode_trailer_steering_command(f).error, CodecError::kChecksumMismatch)
          << byte << ":" << bit;
    }
  }
  CanFrame other_sender = good;
  other_sender.id = (good.id & ~0xFFu) | 0x99u;  // same PGN, another source: CRC covers the id
  EXPECT_EQ(decode_trailer_steering_command(other_sender).error, CodecError::kChecksumMismatch);

  // A correctly protected frame whose raw angle is beyond the valid range (raw 20000).
  CanFrame wide = good;
  wide.data[0] = 0x20;
  wide.data[1] = 0x4E;
  wide.data[7] = e2e_crc(wide.id, wide.data);
  EXPECT_EQ(decode_trailer_steering_command(wide).error, CodecError::kOutOfRange);
  EXPECT_EQ(decode_trailer_steering_feedback(good).error, CodecError::kWrongPgn);
}

}  // namespace
}  // namespace hitch::vio
