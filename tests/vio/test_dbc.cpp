// The independent cross-check of the codec against deploy/hitch.dbc: frames made by our encoder
// for many values (extremes included) are decoded by canmatrix through tests/vio/dbc_decode.py,
// and every signal is compared with the value we encoded (within half a quantum) and with our own
// decoder's result. Every frame of the DBC must be exercised and every signal compared.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "hitch/vio/guidance.hpp"
#include "hitch/vio/position.hpp"
#include "hitch/vio/proprietary.hpp"

namespace hitch::vio {
namespace {

constexpr double kNoOwn = std::numeric_limits<double>::quiet_NaN();

/// One signal as the DBC must decode it: `value` is what we meant to encode (DBC units),
/// `tolerance` half a quantum (0 for integers); `own` is our decoder's value in DBC units.
struct Expected {
  std::string signal;
  double value;
  double tolerance;
  double own = kNoOwn;
  std::string named = {};  ///< The DBC value table's name of the value ("": not checked).
};

struct Case {
  CanFrame frame;
  std::string frame_name;
  std::vector<Expected> signals;
};

const BusAddresses kAddr{};
constexpr double kCurvTol = 0.125 + 1e-9;  // km^-1
constexpr double kAngleTol = 0.00005 + 1e-12;
constexpr double kDegTol = 0.5e-7 + 1e-12;

double en(auto e) { return static_cast<double>(static_cast<unsigned>(e)); }

/// Counter and CRC of a protected frame.
void add_tail(Case& c, unsigned counter) {
  c.signals.push_back({"RollingCounter", static_cast<double>(counter), 0.0});
  c.signals.push_back({"Crc", static_cast<double>(c.frame.data[7]), 0.0});
}

std::vector<Case> guidance_cases() {
  std::vector<Case> cases;
  const std::vector<double> curvatures{
      kMinGuidanceCurvaturePerM, -1.0, -0.1234, -0.00025, 0.0, 0.000125, 0.05, 1.0, 8.03175,
      kMaxGuidanceCurvaturePerM};
  unsigned i = 0;
  for (double k : curvatures) {
    const auto status = static_cast<CurvatureCommandStatus>(i++ % 4);
    const EncodeResult r =
        encode(GuidanceSystemCommand{k, status}, kAddr.controller, kAddr.tractor_steering);
    EXPECT_TRUE(r.ok()) << k;
    const auto d = decode_guidance_system_command(r.frame);
    cases.push_back(
        {r.frame,
         "GuidanceSystemCommand",
         {{"CommandedCurvature", -k * 1000.0, kCurvTol, -*d.message.curvature_per_m * 1000.0},
          {"CurvatureCommandStatus", en(status), 0.0, en(d.message.status)}}});
  }
  // "Not available": raw 0xFFFF, which the DBC shows as 0.25 * 65535 - 8032.
  const EncodeResult na =
      encode(GuidanceSystemCommand{std::nullopt, {}}, kAddr.controller, kAddr.tractor_steering);
  cases.push_back({na.frame,
                   "GuidanceSystemCommand",
                   {{"CommandedCurvature", 8351.75, 0.0}, {"CurvatureCommandStatus", 0.0, 0.0}}});

  for (unsigned v = 0; v < 16; ++v) {
    GuidanceMachineInfo info;
    info.estimated_curvature_per_m = curvatures[v % curvatures.size()];
    info.mechanical_lockout = static_cast<MechanicalLockout>(v & 3u);
    info.steering_readiness = static_cast<SteeringReadiness>((v + 1) & 3u);
    info.steering_input_position = static_cast<SteeringInputPosition>((v + 2) & 3u);
    info.request_reset = static_cast<RequestReset>((v + 3) & 3u);
    info.limit_status = static_cast<GuidanceLimitStatus>(v & 7u);
    info.exit_reason_code = static_cast<std::uint8_t>(v * 4 + 3);  // up to 63
    info.remote_engage_switch = static_cast<RemoteEngageSwitch>((v >> 2) & 3u);
    const EncodeResult r = encode(info, kAddr.tractor_steering, kGlobalAddress);
    EXPECT_TRUE(r.ok());
    const GuidanceMachineInfo m = decode_guidance_machine_info(r.frame).message;
    cases.push_back(
        {r.frame,
         "GuidanceMachineInfo",
         {{"EstimatedCurvature", -*info.estimated_curvature_per_m * 1000.0, kCurvTol,
           -*m.estimated_curvature_per_m * 1000.0},
          {"MechanicalSystemLockout", en(info.mechanical_lockout), 0.0, en(m.mechanical_lockout)},
          {"SteeringSystemReadiness", en(info.steering_readiness), 0.0, en(m.steering_readiness)},
          {"SteeringInputPositionStatus", en(info.steering_input_position), 0.0,
           en(m.steering_input_position)},
          {"RequestResetCommandStatus", en(info.request_reset), 0.0, en(m.request_reset)},
          {"GuidanceLimitStatus", en(info.limit_status), 0.0, en(m.limit_status)},
          {"CommandExitReasonCode", en(info.exit_reason_code), 0.0, en(m.exit_reason_code)},
          {"RemoteEngageSwitchStatus", en(info.remote_engage_switch), 0.0,
           en(m.remote_engage_switch)}}});
  }
  return cases;
}

std::vector<Case> position_cases() {
  std::vector<Case> cases;
  const std::vector<PositionRapidUpdate> positions{
      {90.0, 180.0}, {-90.0, -180.0}, {0.0, 0.0}, {48.1234567, -11.5}, {-33.86881975, 151.20929}};
  for (const PositionRapidUpdate& p : positions) {
    for (const auto& [sa, name] : {std::pair{kAddr.tractor_gnss, "TractorGnssPositionRapid"},
                                   std::pair{kAddr.trailer_gnss, "TrailerGnssPositionRapid"}}) {
      const EncodeResult r = encode(p, sa);
      EXPECT_TRUE(r.ok());
      const PositionRapidUpdate m = decode_position_rapid_update(r.frame).message;
      cases.push_back({r.frame,
                       name,
                       {{"Latitude", p.latitude_deg, kDegTol, m.latitude_deg},
                        {"Longitude", p.longitude_deg, kDegTol, m.longitude_deg}}});
    }
  }
  return cases;
}

std::vector<Case> proprietary_cases() {
  std::vector<Case> cases;
  const std::vector<double> angles{-kMaxProprietaryAngleRad, -0.7, -0.0001, 0.0, 0.00004, 0.12345,
                                   kMaxProprietaryAngleRad};
  unsigned counter = 13;  // wraps during the loop
  for (double a : angles) {
    counter = (counter + 1) & 15u;
    const auto c8 = static_cast<std::uint8_t>(counter);
    const auto mode = static_cast<TrailerSteerMode>(counter & 3u);

    const EncodeResult cmd = encode(TrailerSteeringCommand{a, mode, c8}, kAddr.controller);
    EXPECT_TRUE(cmd.ok());
    const auto cmd_d = decode_trailer_steering_command(cmd.frame).message;
    Case c{cmd.frame,
           "TrailerSteeringCommand",
           {{"CommandedAngle", a, kAngleTol, cmd_d.angle_rad}, {"Mode", en(mode), 0.0}}};
    add_tail(c, counter);
    cases.push_back(c);

    TrailerSteeringFeedback fb{a,
                               mode,
                               (counter & 1u) != 0,
                               (counter & 2u) != 0,
                               (counter & 4u) != 0,
                               c8 == 0 ? std::uint8_t{255} : static_cast<std::uint8_t>(c8 * 7),
                               c8};
    const EncodeResult f = encode(fb, kAddr.trailer_steering);
    EXPECT_TRUE(f.ok());
    const auto fb_d = decode_trailer_steering_feedback(f.frame).message;
    Case cf{f.frame,
            "TrailerSteeringFeedback",
            {{"MeasuredAngle", a, kAngleTol, fb_d.angle_rad},
             {"Mode", en(mode), 0.0},
             {"Fault", fb.fault ? 1.0 : 0.0, 0.0},
             {"ManualOverride", fb.manual_override ? 1.0 : 0.0, 0.0},
             {"AtLimit", fb.at_limit ? 1.0 : 0.0, 0.0},
             {"FaultCode", en(fb.fault_code), 0.0, en(fb_d.fault_code)}}};
    add_tail(cf, counter);
    cases.push_back(cf);

    const auto status = static_cast<AngleSensorStatus>((counter + 1) & 3u);
    const EncodeResult t = encode(TractorSteeringAngle{a, status, c8}, kAddr.steering_angle_sensor);
    EXPECT_TRUE(t.ok());
    const auto t_d = decode_tractor_steering_angle(t.frame).message;
    Case ct{t.frame,
            "TractorSteeringAngle",
            {{"MeasuredAngle", a, kAngleTol, t_d.angle_rad}, {"SensorStatus", en(status), 0.0}}};
    add_tail(ct, counter);
    cases.push_back(ct);
  }

  for (unsigned i = 0; i < 6; ++i) {
    const ControllerHeartbeat hb{static_cast<ControllerState>(i % 5),
                                 static_cast<ControlMode>(i % 4),
                                 static_cast<std::uint16_t>(i == 5 ? 65535 : i * 12345),
                                 static_cast<std::uint8_t>(i == 5 ? 255 : i),
                                 static_cast<std::uint8_t>(i * 50),
                                 static_cast<std::uint8_t>(15 - i)};
    const EncodeResult r = encode(hb, kAddr.controller);
    EXPECT_TRUE(r.ok());
    Case c{r.frame,
           "ControllerHeartbeat",
           {{"ControllerState", en(hb.state), 0.0},
            {"ControlMode", en(hb.mode), 0.0},
            {"CycleCount", en(hb.cycle_count), 0.0},
            {"E2eErrorCount", en(hb.e2e_error_count), 0.0},
            {"SafeStateReason", en(hb.safe_state_reason), 0.0}}};
    add_tail(c, hb.counter);
    cases.push_back(c);
  }
  // The reasons by name: none, the first and last fault codes, off path, path complete.
  const std::vector<std::pair<std::uint8_t, std::string>> reasons{
      {0, "None"},
      {1, "TractorGnssStale"},
      {13, "SendFailure"},
      {14, "OffPath"},
      {kReasonPathComplete, "PathComplete"}};
  for (const auto& [reason, name] : reasons) {
    const ControllerState state =
        reason == kReasonPathComplete ? ControllerState::kStandby : ControllerState::kSafeState;
    const ControllerHeartbeat hb{state, ControlMode::kCentralized, 7, 0, reason, 3};
    const EncodeResult r = encode(hb, kAddr.controller);
    EXPECT_TRUE(r.ok());
    const auto own = decode_controller_heartbeat(r.frame).message;
    Case c{r.frame,
           "ControllerHeartbeat",
           {{"ControllerState", en(state), 0.0},
            {"ControlMode", en(hb.mode), 0.0},
            {"CycleCount", 7.0, 0.0},
            {"E2eErrorCount", 0.0, 0.0},
            {"SafeStateReason", en(reason), 0.0, en(own.safe_state_reason), name}}};
    add_tail(c, hb.counter);
    cases.push_back(c);
  }
  return cases;
}

std::string hex_line(const CanFrame& frame) {
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "%08X ", static_cast<unsigned>(frame.id));
  for (int i = 0; i < frame.dlc; ++i) {
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X",
                       static_cast<unsigned>(frame.data[i]));
  }
  return buf;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DbcCrossCheck, CanmatrixDecodesEverySignalAsEncoded) {
  ASSERT_EQ(access(HITCH_PYTHON3, X_OK), 0)
      << HITCH_PYTHON3 << " is missing: the DBC cross-check needs Debian's python3 with "
      << "python3-canmatrix (run deploy/install-deps.sh)";

  std::vector<Case> cases = guidance_cases();
  for (auto* more : {&position_cases, &proprietary_cases}) {
    for (Case& c : (*more)()) cases.push_back(std::move(c));
  }

  const std::string base = testing::TempDir() + "hitch_dbc_" + std::to_string(getpid());
  const std::string frames_path = base + "_frames.txt";
  const std::string json_path = base + "_decoded.json";
  const std::string err_path = base + "_stderr.txt";
  {
    std::ofstream out(frames_path);
    for (const Case& c : cases) out << hex_line(c.frame) << '\n';
  }
  const std::string command = std::string("'") + HITCH_PYTHON3 + "' '" + HITCH_DBC_DECODE_SCRIPT +
                              "' '" + HITCH_DBC_FILE + "' '" + frames_path + "' > '" + json_path +
                              "' 2> '" + err_path + "'";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << command;
  ASSERT_NE(WEXITSTATUS(status), 3) << read_file(err_path);
  ASSERT_EQ(WEXITSTATUS(status), 0) << command << "\n" << read_file(err_path);

  const nlohmann::json doc = nlohmann::json::parse(read_file(json_path));
  const auto& decoded = doc.at("decoded");
  ASSERT_EQ(decoded.size(), cases.size());

  std::set<std::string> frames_seen;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const auto& d = decoded[i];
    SCOPED_TRACE(c.frame_name + " " + hex_line(c.frame));
    ASSERT_FALSE(d.at("frame").is_null()) << "identifier not in the DBC";
    EXPECT_EQ(d.at("frame").get<std::string>(), c.frame_name);
    frames_seen.insert(c.frame_name);
    if (d.at("signals").contains("Crc")) {
      EXPECT_TRUE(d.at("crc_ok").get<bool>()) << "python's CRC-8/SAE-J1850 disagrees";
    }
    std::set<std::string> compared;
    for (const Expected& e : c.signals) {
      ASSERT_TRUE(d.at("signals").contains(e.signal)) << e.signal << " not in the DBC";
      const double dbc = d.at("signals").at(e.signal).at("phys").get<double>();
      EXPECT_NEAR(dbc, e.value, e.tolerance + 1e-12 * std::abs(e.value)) << e.signal;
      if (!std::isnan(e.own)) {
        EXPECT_NEAR(dbc, e.own, 1e-9 * std::max(1.0, std::abs(e.own))) << e.signal << " (ours)";
      }
      if (!e.named.empty()) {
        const auto& named = d.at("signals").at(e.signal).at("named");
        ASSERT_TRUE(named.is_string()) << e.signal << " " << e.value << " has no name in the DBC";
        EXPECT_EQ(named.get<std::string>(), e.named) << e.signal;
      }
      compared.insert(e.signal);
    }
    std::set<std::string> in_dbc;
    for (const auto& [name, value] : d.at("signals").items()) in_dbc.insert(name);
    EXPECT_EQ(compared, in_dbc) << "every signal of the frame must be compared";
  }
  std::set<std::string> all_frames;
  for (const auto& [name, value] : doc.at("frames").items()) all_frames.insert(name);
  EXPECT_EQ(frames_seen, all_frames) << "every frame of the DBC must be exercised";

  std::remove(frames_path.c_str());
  std::remove(json_path.c_str());
  std::remove(err_path.c_str());
}

TEST(DbcCrossCheck, DbcIdentifiersMatchTheEncoder) {
  // The DBC's ids (without the extended flag) are our encoder's ids at the default addresses.
  const nlohmann::json expected = {
      {"GuidanceSystemCommand", 0x0CAD1380},    {"GuidanceMachineInfo", 0x0CACFF13},
      {"TractorGnssPositionRapid", 0x09F8011C}, {"TrailerGnssPositionRapid", 0x09F8011D},
      {"TrailerSteeringCommand", 0x0CFF5080},   {"TrailerSteeringFeedback", 0x0CFF5181},
      {"TractorSteeringAngle", 0x0CFF5282},     {"ControllerHeartbeat", 0x0CFF5380}};
  EXPECT_EQ(encode(GuidanceSystemCommand{}, kAddr.controller, kAddr.tractor_steering).frame.id,
            expected["GuidanceSystemCommand"].get<std::uint32_t>());
  EXPECT_EQ(encode(GuidanceMachineInfo{}, kAddr.tractor_steering, kGlobalAddress).frame.id,
            expected["GuidanceMachineInfo"].get<std::uint32_t>());
  EXPECT_EQ(encode(ControllerHeartbeat{}, kAddr.controller).frame.id,
            expected["ControllerHeartbeat"].get<std::uint32_t>());
  const std::string dbc = read_file(HITCH_DBC_FILE);
  for (const auto& [name, id] : expected.items()) {
    const std::string line =
        "BO_ " + std::to_string(id.get<std::uint32_t>() | 0x80000000u) + " " + name + ":";
    EXPECT_NE(dbc.find(line), std::string::npos) << line;
  }
}

}  // namespace
}  // namespace hitch::vio
