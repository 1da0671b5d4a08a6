#pragma once
// SampleRow <-> a row of the samples table: eleven columns (what queries filter and aggregate
// on), `payload`, a fixed little-endian layout of most other fields (docs/store.md), and the
// three progress columns of schema version 2 (path_done_m, path_remaining_m, time_to_go_s):
//
//   byte 0      layout (1)
//   bytes 1-232 29 IEEE 754 doubles, little-endian, in the order of kPayloadDoubles
//   bytes 233-  tractor_on_curve, trailer_on_curve, agent_count, agents[0].{agent_id, status,
//               fallback}, agents[1].{agent_id, status, fallback}, estimator_status, has_truth
//
// Payload fields round-trip bit for bit (NaN, -0.0 included).

#include <array>
#include <string>

#include "hitch/db/rows.hpp"
#include "sqlite.hpp"

namespace hitch::db::detail {

inline constexpr unsigned char kPayloadLayout = 1;
inline constexpr std::size_t kPayloadDoubles = 29;
inline constexpr std::size_t kPayloadBytes = 1 + 8 * kPayloadDoubles + 11;
using Payload = std::array<unsigned char, kPayloadBytes>;

/// "run_id, sample_index, ..., payload" in the table's order.
[[nodiscard]] const std::string& sample_columns();
[[nodiscard]] int sample_column_count();
/// Binds parameters 1..sample_column_count(); `payload` must outlive the next step().
void bind_sample(Statement& s, const SampleRow& row, Payload& payload);
/// Reads columns 0..sample_column_count()-1 of the current row. Throws StoreError kCorrupt for
/// a payload of another size or layout.
[[nodiscard]] SampleRow read_sample(const Statement& s);

}  // namespace hitch::db::detail
