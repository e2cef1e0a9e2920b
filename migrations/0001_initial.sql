-- bblib library schema, version 1 (docs/storage_format.md describes every table).
-- Feature names are values: no table has a column per feature.

-- Facts about the library: 'uuid' (v4, made at creation), 'created_at_ms'.
CREATE TABLE meta (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL
) WITHOUT ROWID;

-- Case bases; revision grows with every schema change (readers' caches compare it).
CREATE TABLE casebases (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  revision INTEGER NOT NULL DEFAULT 0
);

-- State, performance and parameter features of a case base, in schema order (position).
CREATE TABLE features (
  id INTEGER PRIMARY KEY,
  casebase_id INTEGER NOT NULL REFERENCES casebases(id),
  role TEXT NOT NULL CHECK (role IN ('state', 'performance', 'parameter')),
  position INTEGER NOT NULL,
  name TEXT NOT NULL,
  unit TEXT NOT NULL,
  min REAL NOT NULL,
  max REAL NOT NULL,
  step REAL,                -- state features
  weight REAL,              -- state features
  kind TEXT CHECK (kind IN ('action', 'meta')),  -- performance features
  optimum TEXT CHECK (optimum IN ('', 'min', 'max')),  -- performance features
  UNIQUE (casebase_id, role, position),
  UNIQUE (casebase_id, role, name)
);

CREATE TABLE feature_aliases (
  feature_id INTEGER NOT NULL REFERENCES features(id),
  position INTEGER NOT NULL,
  alias TEXT NOT NULL,
  PRIMARY KEY (feature_id, position)
) WITHOUT ROWID;

-- Behaviors by content: hash = SHA-256 of the canonical JSON (name left out).
CREATE TABLE behaviors (
  id INTEGER PRIMARY KEY,
  casebase_id INTEGER NOT NULL REFERENCES casebases(id),
  hash TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('parameter', 'graph')),
  canonical TEXT NOT NULL,
  UNIQUE (casebase_id, hash)
);

-- Names of behaviors: position 0 is the primary name, the others are aliases.
CREATE TABLE behavior_names (
  casebase_id INTEGER NOT NULL REFERENCES casebases(id),
  name TEXT NOT NULL,
  behavior_id INTEGER NOT NULL REFERENCES behaviors(id),
  position INTEGER NOT NULL,
  PRIMARY KEY (casebase_id, name),
  UNIQUE (behavior_id, position)
) WITHOUT ROWID;

-- Configurations by content: topology (a graph behavior or NULL), merge type, and their
-- weighted parameter behaviors in configuration_behaviors.
CREATE TABLE configurations (
  id INTEGER PRIMARY KEY,
  casebase_id INTEGER NOT NULL REFERENCES casebases(id),
  hash TEXT NOT NULL,
  topology_id INTEGER REFERENCES behaviors(id),
  merge_type TEXT NOT NULL,
  canonical TEXT NOT NULL,
  UNIQUE (casebase_id, hash)
);

CREATE TABLE configuration_behaviors (
  configuration_id INTEGER NOT NULL REFERENCES configurations(id),
  position INTEGER NOT NULL,
  behavior_id INTEGER NOT NULL REFERENCES behaviors(id),
  weight REAL NOT NULL,
  PRIMARY KEY (configuration_id, position)
) WITHOUT ROWID;

CREATE TABLE configuration_names (
  casebase_id INTEGER NOT NULL REFERENCES casebases(id),
  name TEXT NOT NULL,
  configuration_id INTEGER NOT NULL REFERENCES configurations(id),
  position INTEGER NOT NULL,
  PRIMARY KEY (casebase_id, name),
  UNIQUE (configuration_id, position)
) WITHOUT ROWID;

-- Discretized contexts, unique per case base by Context::Key; one bin row per feature it has.
CREATE TABLE contexts (
  id INTEGER PRIMARY KEY,
  casebase_id INTEGER NOT NULL REFERENCES casebases(id),
  key TEXT NOT NULL,
  UNIQUE (casebase_id, key)
);

CREATE TABLE context_bins (
  context_id INTEGER NOT NULL REFERENCES contexts(id),
  feature_id INTEGER NOT NULL REFERENCES features(id),
  bin INTEGER NOT NULL,
  PRIMARY KEY (context_id, feature_id)
) WITHOUT ROWID;

-- Evaluations: the pool of their contributions (experiences and aggregates below).
CREATE TABLE evaluations (
  id INTEGER PRIMARY KEY,
  configuration_id INTEGER NOT NULL REFERENCES configurations(id),
  context_id INTEGER NOT NULL REFERENCES contexts(id),
  setup TEXT NOT NULL,
  n INTEGER NOT NULL,
  failures INTEGER NOT NULL,
  UNIQUE (configuration_id, context_id, setup)
);

-- Per performance feature statistics of an evaluation (a row only where count > 0).
CREATE TABLE evaluation_stats (
  evaluation_id INTEGER NOT NULL REFERENCES evaluations(id) ON DELETE CASCADE,
  feature_id INTEGER NOT NULL REFERENCES features(id),
  count INTEGER NOT NULL,
  mean REAL NOT NULL,
  m2 REAL NOT NULL,
  cycle_count INTEGER NOT NULL,
  cycle_mean REAL NOT NULL,
  PRIMARY KEY (evaluation_id, feature_id)
) WITHOUT ROWID;

-- The append-only experience log. Keyed by (origin library UUID, experience_id); id orders all
-- contributions of the library (experiences and aggregates share one id sequence).
CREATE TABLE experiences (
  id INTEGER PRIMARY KEY,
  casebase_id INTEGER NOT NULL REFERENCES casebases(id),
  origin TEXT NOT NULL,
  experience_id TEXT NOT NULL,
  digest TEXT NOT NULL,
  configuration_id INTEGER NOT NULL REFERENCES configurations(id),
  setup TEXT NOT NULL,
  source TEXT NOT NULL,
  outcome TEXT NOT NULL CHECK (outcome IN ('ok', 'failure')),
  committed_at_ms INTEGER NOT NULL,
  evaluation_id INTEGER NOT NULL REFERENCES evaluations(id),
  UNIQUE (casebase_id, origin, experience_id)
);
CREATE INDEX experiences_by_evaluation ON experiences(evaluation_id);

-- Raw state values (as reported, not clamped) and per-feature cycle mean and std.
CREATE TABLE experience_state (
  experience_id INTEGER NOT NULL REFERENCES experiences(id) ON DELETE CASCADE,
  feature_id INTEGER NOT NULL REFERENCES features(id),
  value REAL NOT NULL,
  PRIMARY KEY (experience_id, feature_id)
) WITHOUT ROWID;

CREATE TABLE experience_performance (
  experience_id INTEGER NOT NULL REFERENCES experiences(id) ON DELETE CASCADE,
  feature_id INTEGER NOT NULL REFERENCES features(id),
  mean REAL NOT NULL,
  std REAL,                 -- NULL: the cycle std was not given
  PRIMARY KEY (experience_id, feature_id)
) WITHOUT ROWID;

-- Imported aggregates (a paper YAML evaluation entry), keyed by the digest of the entry.
-- content is a digest of everything else, so a known key with other content is a conflict.
CREATE TABLE aggregates (
  id INTEGER PRIMARY KEY,
  casebase_id INTEGER NOT NULL REFERENCES casebases(id),
  digest TEXT NOT NULL,
  content TEXT NOT NULL,
  configuration_id INTEGER NOT NULL REFERENCES configurations(id),
  setup TEXT NOT NULL,
  source TEXT NOT NULL,
  context_id INTEGER NOT NULL REFERENCES contexts(id),
  n INTEGER NOT NULL,
  failures INTEGER NOT NULL,
  committed_at_ms INTEGER NOT NULL,
  evaluation_id INTEGER NOT NULL REFERENCES evaluations(id),
  UNIQUE (casebase_id, digest)
);
CREATE INDEX aggregates_by_evaluation ON aggregates(evaluation_id);

CREATE TABLE aggregate_stats (
  aggregate_id INTEGER NOT NULL REFERENCES aggregates(id) ON DELETE CASCADE,
  feature_id INTEGER NOT NULL REFERENCES features(id),
  count INTEGER NOT NULL,
  mean REAL NOT NULL,
  m2 REAL NOT NULL,
  cycle_count INTEGER NOT NULL,
  cycle_mean REAL NOT NULL,
  PRIMARY KEY (aggregate_id, feature_id)
) WITHOUT ROWID;
