-- bblib library schema, version 3: an evaluation's per-feature statistics in one BLOB of its
-- row instead of one evaluation_stats row per feature (docs/storage_format.md, "Evaluation
-- statistics", defines the encoding). Recording rewrites them on every batch, and the
-- multi-row upsert into evaluation_stats was the writer's largest statement.
--
-- After this file the migrator runs a code step in the same transaction
-- (MoveEvaluationStatsIntoBlobs, storage/experience_values.cc): it fills the column from
-- evaluation_stats, bit for bit, and drops that table.

-- Per performance feature, schema order: count (int64), mean, m2 (binary64), cycle_count
-- (int64), cycle_mean (binary64), little-endian; 40 bytes each.
ALTER TABLE evaluations ADD COLUMN stats BLOB NOT NULL DEFAULT x'';
