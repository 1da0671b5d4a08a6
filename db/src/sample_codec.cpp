#include "sample_codec.hpp"

#include <bit>
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace hitch::db::detail {
namespace {

// The payload's fields in their order (one list for both directions).
template <class Row, class D, class B>
void visit_payload(Row& r, D&& real, B&& byte) {
  real(r.x_t_m), real(r.y_t_m), real(r.psi_t_rad);
  real(r.x_i_m), real(r.y_i_m), real(r.psi_i_rad);
  real(r.mu), real(r.kappa), real(r.eta);
  real(r.ref_tractor_x_m), real(r.ref_tractor_y_m), real(r.ref_trailer_x_m);
  real(r.ref_trailer_y_m);
  real(r.cmd_tractor_rad), real(r.cmd_trailer_rad), real(r.meas_tractor_rad);
  real(r.meas_trailer_rad);
  real(r.gnss_to_command_s), real(r.progress_m);
  real(r.agents[0].preparation_s), real(r.agents[0].feedback_s);
  real(r.agents[1].preparation_s), real(r.agents[1].feedback_s);
  real(r.estimator_preparation_s), real(r.estimator_feedback_s);
  real(r.true_x_t_m), real(r.true_y_t_m), real(r.true_x_i_m), real(r.true_y_i_m);  // 29
  byte(r.tractor_on_curve), byte(r.trailer_on_curve), byte(r.agent_count);
  byte(r.agents[0].agent_id), byte(r.agents[0].status), byte(r.agents[0].fallback);
  byte(r.agents[1].agent_id), byte(r.agents[1].status), byte(r.agents[1].fallback);
  byte(r.estimator_status), byte(r.has_truth);  // 11
}

constexpr const char* kColumns =
    "run_id, sample_index, t_s, wall_unix_ns, mode, state, faults, steering, tractor_error_m, "
    "trailer_error_m, lateness_s, payload, path_done_m, path_remaining_m, time_to_go_s";
constexpr int kColumnCount = 15;

void encode(const SampleRow& row, Payload& p) {
  std::size_t at = 0;
  p[at++] = kPayloadLayout;
  visit_payload(
      row,
      [&](double v) {
        const auto bits = std::bit_cast<std::uint64_t>(v);
        for (int k = 0; k < 8; ++k) p[at++] = static_cast<unsigned char>(bits >> (8 * k));
      },
      [&](auto v) { p[at++] = static_cast<unsigned char>(v); });
}

void decode(const unsigned char* p, SampleRow& row) {
  std::size_t at = 1;
  visit_payload(
      row,
      [&](double& v) {
        std::uint64_t bits = 0;
        for (int k = 0; k < 8; ++k) bits |= static_cast<std::uint64_t>(p[at++]) << (8 * k);
        v = std::bit_cast<double>(bits);
      },
      [&](auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) {
          v = p[at++] != 0;
        } else {
          v = static_cast<T>(p[at++]);
        }
      });
}

}  // namespace

const std::string& sample_columns() {
  static const std::string columns = kColumns;
  return columns;
}
int sample_column_count() { return kColumnCount; }

void bind_sample(Statement& s, const SampleRow& row, Payload& payload) {
  s.bind(1, row.run_id);
  s.bind(2, row.index);
  s.bind(3, row.t_s);
  s.bind(4, row.wall_unix_ns);
  s.bind(5, static_cast<std::int64_t>(row.mode));
  s.bind(6, static_cast<std::int64_t>(row.state));
  s.bind(7, static_cast<std::int64_t>(row.faults));
  s.bind(8, static_cast<std::int64_t>(row.steering));
  s.bind(9, row.tractor_error_m);
  s.bind(10, row.trailer_error_m);
  s.bind(11, row.lateness_s);
  encode(row, payload);
  s.bind_static_blob(12, payload.data(), payload.size());
  s.bind(13, row.path_done_m);  // schema version 2
  s.bind(14, row.path_remaining_m);
  s.bind(15, row.time_to_go_s);
}

SampleRow read_sample(const Statement& s) {
  SampleRow row;
  row.run_id = s.int64(0);
  row.index = s.int64(1);
  row.t_s = s.real(2);
  row.wall_unix_ns = s.int64(3);
  row.mode = static_cast<std::uint8_t>(s.int64(4));
  row.state = static_cast<std::uint8_t>(s.int64(5));
  row.faults = static_cast<std::uint32_t>(s.int64(6));
  row.steering = s.int64(7) != 0;
  row.tractor_error_m = s.real(8);
  row.trailer_error_m = s.real(9);
  row.lateness_s = s.real(10);
  const auto [data, size] = s.blob(11);
  if (size != kPayloadBytes || data[0] != kPayloadLayout) {
    throw StoreError(StoreErrorKind::kCorrupt,
                     "sample " + std::to_string(row.index) + " of run " +
                         std::to_string(row.run_id) + ": payload of " + std::to_string(size) +
                         " bytes" + (size > 0 ? ", layout " + std::to_string(data[0]) : "") +
                         " (expected " + std::to_string(kPayloadBytes) + " bytes, layout 1)");
  }
  decode(data, row);
  row.path_done_m = s.real(12);
  row.path_remaining_m = s.real(13);
  row.time_to_go_s = s.real(14);
  return row;
}

}  // namespace hitch::db::detail
