-- bblib library schema, version 2: an experience's values in two BLOB columns of its row
-- instead of one row per value in experience_state / experience_performance
-- (docs/storage_format.md, "Experience values", defines the encoding).
--
-- SQL cannot build these BLOBs, so after this file the migrator runs a code step in the same
-- transaction (MoveExperienceValuesIntoBlobs, storage/experience_values.cc): it fills the
-- columns from the two tables, bit for bit, and drops the tables.

-- One IEEE-754 binary64 per state feature, little-endian, schema order; NaN: not given.
ALTER TABLE experiences ADD COLUMN state BLOB NOT NULL DEFAULT x'';
-- (cycle mean, within-cycle std) per performance feature; NaN: not given.
ALTER TABLE experiences ADD COLUMN performance BLOB NOT NULL DEFAULT x'';
