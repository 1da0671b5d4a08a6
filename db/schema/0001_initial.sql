-- hitch run store, schema version 1. Applied once, in one transaction, by Store::open on a new
-- database (PRAGMA user_version 0 -> 1). Never edit a released migration: add 0002_*.sql.
-- Units are in the column names, as in the C++ row types (hitch/db/rows.hpp).

PRAGMA application_id = 1212765251;  -- 0x48495443, "HITC": a hitch run store

-- One row per run: guidance engaged -> stopped (or explicit start/stop).
CREATE TABLE runs (
  id INTEGER PRIMARY KEY,
  controller TEXT NOT NULL,
  trajectory_id TEXT NOT NULL,
  scenario_or_transport TEXT NOT NULL,
  started_unix_ms INTEGER NOT NULL,
  config_json TEXT NOT NULL,
  state TEXT NOT NULL DEFAULT 'running' CHECK (state IN ('running', 'ended', 'aborted')),
  ended_unix_ms INTEGER,
  outcome TEXT CHECK (outcome IN ('completed', 'stopped', 'aborted', 'safe_state')),
  reason TEXT,
  summary_json TEXT,
  -- Maintained in the transaction that appends the samples (no COUNT(*) over samples).
  sample_count INTEGER NOT NULL DEFAULT 0,
  first_sample_t_s REAL,
  last_sample_t_s REAL,
  last_sample_wall_unix_ns INTEGER
);
CREATE INDEX runs_started ON runs (started_unix_ms, id);
CREATE INDEX runs_controller_started ON runs (controller, started_unix_ms, id);
CREATE INDEX runs_trajectory_started ON runs (trajectory_id, started_unix_ms, id);
CREATE INDEX runs_running ON runs (state) WHERE state = 'running';

-- One row per control sample (0.1 s). The columns are what history queries filter, sort or
-- aggregate on; the other fields are packed into `payload` (fixed layout, docs/store.md: reading
-- 51 separate columns made the one-hour query ~3x slower). A NULL in a REAL column is a NaN.
CREATE TABLE samples (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  sample_index INTEGER NOT NULL,
  t_s REAL NOT NULL,
  wall_unix_ns INTEGER NOT NULL,
  mode INTEGER NOT NULL,
  state INTEGER NOT NULL,
  faults INTEGER NOT NULL,
  steering INTEGER NOT NULL,
  tractor_error_m REAL,
  trailer_error_m REAL,
  lateness_s REAL,
  payload BLOB NOT NULL  -- layout 1: 1 byte layout, 29 little-endian IEEE doubles, 11 bytes
);
CREATE UNIQUE INDEX samples_run_index ON samples (run_id, sample_index);
-- Time ranges in time order, decimation (sample_index % n) decided on the index alone.
CREATE INDEX samples_run_time ON samples (run_id, t_s, sample_index);

-- Mode switches, faults, supervisor actions. run_id NULL: not in a run.
CREATE TABLE events (
  id INTEGER PRIMARY KEY,
  run_id INTEGER REFERENCES runs (id) ON DELETE CASCADE,
  wall_unix_ns INTEGER NOT NULL,
  sample_index INTEGER NOT NULL,
  kind TEXT NOT NULL,
  detail_json TEXT NOT NULL
);
CREATE INDEX events_run ON events (run_id, id);

-- Uploaded trajectories: one id per name ('traj-<seq>'), versions 1, 2, ... per id.
CREATE TABLE trajectory_names (
  seq INTEGER PRIMARY KEY,
  id TEXT NOT NULL UNIQUE,
  name TEXT NOT NULL UNIQUE
);
CREATE TABLE trajectories (
  id TEXT NOT NULL REFERENCES trajectory_names (id),
  version INTEGER NOT NULL CHECK (version >= 1),
  content_hash TEXT NOT NULL,  -- SHA-256 hex of canonical_json
  format TEXT NOT NULL,
  canonical_json TEXT NOT NULL,
  created_unix_ms INTEGER NOT NULL,
  PRIMARY KEY (id, version)
);
CREATE INDEX trajectories_hash ON trajectories (id, content_hash);

-- At most one row: the trajectory version the vehicle follows.
CREATE TABLE active_trajectory (
  slot INTEGER PRIMARY KEY CHECK (slot = 1),
  id TEXT NOT NULL,
  version INTEGER NOT NULL,
  FOREIGN KEY (id, version) REFERENCES trajectories (id, version)
);
