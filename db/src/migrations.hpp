#pragma once
// The schema migrations: db/schema/NNNN_*.sql embedded at build time (migrations_generated.cpp,
// from db/cmake/embed_sql.cmake), applied in order by migrate(). PRAGMA user_version is the
// number of migrations applied.

#include <cstdint>
#include <span>
#include <string_view>

struct sqlite3;

namespace hitch::db::detail {

struct Migration {
  std::string_view name;  ///< "0001_initial.sql": produces schema version 1.
  std::string_view sql;
};

/// The migrations of this code, in order (generated).
[[nodiscard]] std::span<const Migration> migrations() noexcept;

/// PRAGMA application_id of a hitch run store (0x48495443, "HITC"; set by 0001_initial.sql).
inline constexpr std::int32_t kApplicationId = 0x48495443;

/// Brings `db` to version scripts.size(): applies scripts[v], scripts[v+1], ... from its
/// user_version v, each with its user_version update in one transaction (BEGIN IMMEDIATE, so
/// that two processes opening a new file at once migrate it once). A failed script is rolled
/// back (the earlier ones stay) and throws StoreError kSchema naming it; a database newer than
/// the scripts throws kSchema without change. Returns the version reached.
int migrate(sqlite3* db, std::span<const Migration> scripts);

}  // namespace hitch::db::detail
