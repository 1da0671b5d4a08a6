# hitch::db: the SQLite run store (runs, samples, events, trajectories) and its writer thread.
# Depends on nothing of hitch: it defines its own row types; server/app maps telemetry to rows.
# SQLite and OpenSSL stay private (no sqlite3* or EVP type in the public headers).
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)  # SHA-256 of trajectory content

# The migrations, in order; the i-th is named NNNN_*.sql with NNNN = i. Never edit a released one.
set(HITCH_DB_MIGRATIONS
  ${CMAKE_CURRENT_SOURCE_DIR}/schema/0001_initial.sql
  ${CMAKE_CURRENT_SOURCE_DIR}/schema/0002_path_progress.sql
)
set(HITCH_DB_MIGRATIONS_CPP ${CMAKE_CURRENT_BINARY_DIR}/migrations_generated.cpp)
add_custom_command(
  OUTPUT ${HITCH_DB_MIGRATIONS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${HITCH_DB_MIGRATIONS_CPP} "-DSCRIPTS=${HITCH_DB_MIGRATIONS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_sql.cmake
  DEPENDS ${HITCH_DB_MIGRATIONS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_sql.cmake
  COMMENT "Embedding the db/schema migrations"
  VERBATIM)

add_library(hitch_db STATIC
  src/migrations.cpp
  src/rows.cpp
  src/sample_codec.cpp
  src/sha256.cpp
  src/sqlite.cpp
  src/store.cpp
  src/store_runs.cpp
  src/store_samples.cpp
  src/store_trajectories.cpp
  src/store_writer.cpp
  ${HITCH_DB_MIGRATIONS_CPP}
)
add_library(hitch::db ALIAS hitch_db)
target_compile_features(hitch_db PUBLIC cxx_std_20)
target_include_directories(hitch_db PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hitch_db PUBLIC Threads::Threads
                               PRIVATE SQLite::SQLite3 OpenSSL::Crypto hitch::warnings)
