// The values of one experience as two BLOB columns of `experiences` (schema version 2,
// docs/storage_format.md "Experience values"): `state` holds one IEEE-754 binary64 per state
// feature, `performance` two (the cycle mean, then the within-cycle std) per performance
// feature, little-endian, positional in the case base's schema order, NaN for a value not
// given. A BLOB may be shorter than the schema (features appended after the experience was
// recorded, or written by a migration): the missing trailing positions are not given.
//
// value_migrations.h moves older libraries' value rows into these BLOBs.
//
// Likewise `evaluations.stats` (schema version 3): per performance feature, in schema order,
// count (int64), mean, m2 (binary64), cycle_count (int64), cycle_mean (binary64), little-endian,
// 40 bytes; a shorter BLOB leaves the trailing features empty.
//
// Plain functions; thread-compatible. A BLOB whose length is not a whole number of values, or
// that holds more values than the schema has features, decodes to kDataLoss.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/experience.h"
#include "core/stats.h"
#include "core/status.h"
#include "storage/sqlite_connection.h"

namespace bblib {

// Replaces `*out` with the encoding of `state` (NaN where not given).
void EncodeStateValues(const std::vector<double>& state, std::string* out);
// Replaces `*out` with the encoding of `performance` ((mean, std); NaN where not given).
void EncodePerformanceValues(const std::vector<PerformanceValue>& performance, std::string* out);

// Decodes a `state` BLOB into `width` values (kAbsent where not given). On a corrupt BLOB,
// kDataLoss saying what is wrong (the caller names the experience).
Status DecodeStateValues(std::string_view blob, std::size_t width, std::vector<double>* out);
// Decodes a `performance` BLOB into `width` (mean, std) pairs (kAbsent where not given).
Status DecodePerformanceValues(std::string_view blob, std::size_t width,
                               std::vector<std::pair<double, double>>* out);

// Replaces `*out` with the encoding of `features` (an empty feature as FeatureStats{}).
void EncodeFeatureStats(const std::vector<FeatureStats>& features, std::string* out);
// Decodes an `evaluations.stats` BLOB into `width` features; kDataLoss when corrupt.
Status DecodeFeatureStats(std::string_view blob, std::size_t width,
                          std::vector<FeatureStats>* out);

// The message prefix naming an experience whose values are corrupt.
std::string CorruptExperience(const std::string& display, const std::string& origin,
                              const std::string& experience_id);

// The message prefix naming an evaluation row whose statistics are corrupt.
std::string CorruptEvaluation(const std::string& display, std::int64_t id);

}  // namespace bblib
