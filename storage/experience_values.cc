#include "storage/experience_values.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <unordered_map>

namespace bblib {

namespace {

constexpr std::size_t kValueBytes = 8;  // one IEEE-754 binary64
// Experiences converted per round of migration 0002 (bounds its memory on large libraries).
constexpr std::int64_t kMigrationChunk = 2048;

static_assert(std::numeric_limits<double>::is_iec559, "the BLOBs hold IEEE-754 binary64");

// Appends `value` little-endian; every NaN is written as kAbsent's bits (one "not given").
void Append(double value, char* out) {
  std::uint64_t bits = std::bit_cast<std::uint64_t>(std::isnan(value) ? kAbsent : value);
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(out, &bits, kValueBytes);
  } else {
    for (std::size_t i = 0; i < kValueBytes; ++i) {
      out[i] = static_cast<char>((bits >> (8 * i)) & 0xff);
    }
  }
}

void AppendInt(std::int64_t value, char* out) {
  auto bits = static_cast<std::uint64_t>(value);
  for (std::size_t i = 0; i < kValueBytes; ++i) {
    out[i] = static_cast<char>((bits >> (8 * i)) & 0xff);
  }
}

std::int64_t ReadInt(const char* in) {
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < kValueBytes; ++i) {
    bits |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[i])) << (8 * i);
  }
  return static_cast<std::int64_t>(bits);
}

// A double as stored, NaN included (the statistics have no "not given").
void AppendExact(double value, char* out) {
  AppendInt(static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(value)), out);
}
double ReadExact(const char* in) {
  return std::bit_cast<double>(static_cast<std::uint64_t>(ReadInt(in)));
}

constexpr std::size_t kFeatureStatsBytes = 5 * kValueBytes;

double Read(const char* in) {
  std::uint64_t bits = 0;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(&bits, in, kValueBytes);
  } else {
    for (std::size_t i = 0; i < kValueBytes; ++i) {
      bits |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[i])) << (8 * i);
    }
  }
  double value = std::bit_cast<double>(bits);
  return std::isnan(value) ? kAbsent : value;
}

// kDataLoss unless `blob` holds a whole number of `per`-value entries, at most `width`.
Status CheckLength(std::string_view blob, std::size_t per, std::size_t width, const char* what) {
  std::size_t entry = per * kValueBytes;
  if (blob.size() % entry != 0 || blob.size() / entry > width) {
    return DataLoss(std::string(what) + " values are corrupt: " + std::to_string(blob.size()) +
                    " bytes, expected a multiple of " + std::to_string(entry) + " up to " +
                    std::to_string(entry * width));
  }
  return Status::Ok();
}

}  // namespace

void EncodeStateValues(const std::vector<double>& state, std::string* out) {
  out->resize(state.size() * kValueBytes);
  char* p = out->data();
  for (double value : state) {
    Append(value, p);
    p += kValueBytes;
  }
}

void EncodePerformanceValues(const std::vector<PerformanceValue>& performance, std::string* out) {
  out->resize(performance.size() * 2 * kValueBytes);
  char* p = out->data();
  for (const PerformanceValue& value : performance) {
    // A std without its mean is not given either (the fold reads the std only with a mean).
    Append(value.mean, p);
    Append(std::isnan(value.mean) ? kAbsent : value.std, p + kValueBytes);
    p += 2 * kValueBytes;
  }
}

Status DecodeStateValues(std::string_view blob, std::size_t width, std::vector<double>* out) {
  BBLIB_RETURN_IF_ERROR(CheckLength(blob, 1, width, "state"));
  out->assign(width, kAbsent);
  std::size_t given = blob.size() / kValueBytes;
  for (std::size_t i = 0; i < given; ++i) (*out)[i] = Read(blob.data() + i * kValueBytes);
  return Status::Ok();
}

Status DecodePerformanceValues(std::string_view blob, std::size_t width,
                               std::vector<std::pair<double, double>>* out) {
  BBLIB_RETURN_IF_ERROR(CheckLength(blob, 2, width, "performance"));
  out->assign(width, {kAbsent, kAbsent});
  std::size_t given = blob.size() / (2 * kValueBytes);
  for (std::size_t i = 0; i < given; ++i) {
    const char* p = blob.data() + i * 2 * kValueBytes;
    (*out)[i] = {Read(p), Read(p + kValueBytes)};
  }
  return Status::Ok();
}

void EncodeFeatureStats(const std::vector<FeatureStats>& features, std::string* out) {
  out->resize(features.size() * kFeatureStatsBytes);
  char* p = out->data();
  for (const FeatureStats& given : features) {
    // No row in version 2 meant FeatureStats{}: an empty feature is written as one.
    FeatureStats f = given.count == 0 && given.cycle_count == 0 ? FeatureStats{} : given;
    AppendInt(f.count, p);
    AppendExact(f.mean, p + kValueBytes);
    AppendExact(f.m2, p + 2 * kValueBytes);
    AppendInt(f.cycle_count, p + 3 * kValueBytes);
    AppendExact(f.cycle_mean, p + 4 * kValueBytes);
    p += kFeatureStatsBytes;
  }
}

Status DecodeFeatureStats(std::string_view blob, std::size_t width,
                          std::vector<FeatureStats>* out) {
  BBLIB_RETURN_IF_ERROR(CheckLength(blob, 5, width, "statistics"));
  out->assign(width, FeatureStats{});
  std::size_t given = blob.size() / kFeatureStatsBytes;
  for (std::size_t i = 0; i < given; ++i) {
    const char* p = blob.data() + i * kFeatureStatsBytes;
    (*out)[i] = {ReadInt(p), ReadExact(p + kValueBytes), ReadExact(p + 2 * kValueBytes),
                 ReadInt(p + 3 * kValueBytes), ReadExact(p + 4 * kValueBytes)};
  }
  return Status::Ok();
}

std::string CorruptExperience(const std::string& display, const std::string& origin,
                              const std::string& experience_id) {
  return display + ": experience '" + experience_id + "' (origin " + origin + ")";
}

std::string CorruptEvaluation(const std::string& display, std::int64_t id) {
  return display + ": evaluation row " + std::to_string(id);
}

Status MoveExperienceValuesIntoBlobs(Connection* connection) {
  // Each feature's index in its case base's schema order: its rank by position, exactly as
  // LoadCaseBase numbers them.
  struct Feature {
    std::int64_t casebase;
    bool state;
    std::size_t index;
  };
  std::unordered_map<std::int64_t, Feature> features;
  std::map<std::int64_t, std::pair<std::size_t, std::size_t>> widths;  // (state, performance)
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id, casebase_id, role FROM features WHERE role IN "
                            "('state', 'performance') ORDER BY casebase_id, role, position"));
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      bool state = stmt.Text(2) == "state";
      auto& width = widths[stmt.Int(1)];
      std::size_t& next = state ? width.first : width.second;
      features[stmt.Int(0)] = {stmt.Int(1), state, next++};
    }
  }
  struct Row {
    std::int64_t id;
    std::int64_t casebase;
    std::vector<double> state;
    std::vector<PerformanceValue> performance;
  };
  std::vector<Row> rows;
  std::string state_blob, performance_blob;
  std::int64_t after = 0;
  while (true) {
    rows.clear();
    {
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt, connection->Prepare("SELECT id, casebase_id FROM experiences WHERE "
                                              "id > ? ORDER BY id LIMIT ?"));
      stmt.Bind(1, after).Bind(2, kMigrationChunk);
      while (true) {
        BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
        if (!row) break;
        auto width = widths[stmt.Int(1)];
        rows.push_back({stmt.Int(0), stmt.Int(1), std::vector<double>(width.first, kAbsent),
                        std::vector<PerformanceValue>(width.second)});
      }
    }
    if (rows.empty()) break;
    auto find = [&](std::int64_t id) -> Row* {
      auto it = std::lower_bound(rows.begin(), rows.end(), id,
                                 [](const Row& r, std::int64_t v) { return r.id < v; });
      return it != rows.end() && it->id == id ? &*it : nullptr;
    };
    // The feature's position in the row, or null for a row no reader of version 1 saw (a
    // feature of another role or case base: those readers skipped it too).
    auto index = [&](const Row& row, std::int64_t feature_id, bool state) -> const Feature* {
      auto it = features.find(feature_id);
      if (it == features.end() || it->second.casebase != row.casebase ||
          it->second.state != state) {
        return nullptr;
      }
      return &it->second;
    };
    {
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt,
          connection->Prepare("SELECT experience_id, feature_id, value FROM experience_state "
                              "WHERE experience_id BETWEEN ? AND ?"));
      stmt.Bind(1, rows.front().id).Bind(2, rows.back().id);
      while (true) {
        BBLIB_ASSIGN_OR_RETURN(bool more, stmt.Step());
        if (!more) break;
        Row* row = find(stmt.Int(0));
        if (row == nullptr) continue;
        const Feature* feature = index(*row, stmt.Int(1), true);
        if (feature != nullptr) row->state[feature->index] = stmt.Double(2);
      }
    }
    {
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt,
          connection->Prepare("SELECT experience_id, feature_id, mean, std FROM "
                              "experience_performance WHERE experience_id BETWEEN ? AND ?"));
      stmt.Bind(1, rows.front().id).Bind(2, rows.back().id);
      while (true) {
        BBLIB_ASSIGN_OR_RETURN(bool more, stmt.Step());
        if (!more) break;
        Row* row = find(stmt.Int(0));
        if (row == nullptr) continue;
        const Feature* feature = index(*row, stmt.Int(1), false);
        if (feature == nullptr) continue;
        row->performance[feature->index] = {stmt.Double(2),
                                            stmt.IsNull(3) ? kAbsent : stmt.Double(3)};
      }
    }
    for (const Row& row : rows) {
      EncodeStateValues(row.state, &state_blob);
      EncodePerformanceValues(row.performance, &performance_blob);
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt,
          connection->Prepare("UPDATE experiences SET state = ?, performance = ? WHERE id = ?"));
      stmt.BindBlobRef(1, state_blob).BindBlobRef(2, performance_blob).Bind(3, row.id);
      BBLIB_RETURN_IF_ERROR(stmt.Run());
    }
    after = rows.back().id;
  }
  return connection->Exec("DROP TABLE experience_state; DROP TABLE experience_performance;");
}

Status MoveEvaluationStatsIntoBlobs(Connection* connection) {
  // Each performance feature's index in its case base's schema order (as LoadCaseBase).
  std::unordered_map<std::int64_t, std::pair<std::int64_t, std::size_t>> features;
  std::map<std::int64_t, std::size_t> widths;
  {
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT id, casebase_id FROM features WHERE role = 'performance' "
                            "ORDER BY casebase_id, position"));
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
      if (!row) break;
      features[stmt.Int(0)] = {stmt.Int(1), widths[stmt.Int(1)]++};
    }
  }
  struct Row {
    std::int64_t id;
    std::int64_t casebase;
    std::vector<FeatureStats> features;
  };
  std::vector<Row> rows;
  std::string blob;
  std::int64_t after = 0;
  while (true) {
    rows.clear();
    {
      BBLIB_ASSIGN_OR_RETURN(
          Statement stmt,
          connection->Prepare("SELECT v.id, x.casebase_id FROM evaluations v JOIN contexts x ON "
                              "x.id = v.context_id WHERE v.id > ? ORDER BY v.id LIMIT ?"));
      stmt.Bind(1, after).Bind(2, kMigrationChunk);
      while (true) {
        BBLIB_ASSIGN_OR_RETURN(bool row, stmt.Step());
        if (!row) break;
        rows.push_back(
            {stmt.Int(0), stmt.Int(1), std::vector<FeatureStats>(widths[stmt.Int(1)])});
      }
    }
    if (rows.empty()) break;
    BBLIB_ASSIGN_OR_RETURN(
        Statement stmt,
        connection->Prepare("SELECT evaluation_id, feature_id, count, mean, m2, cycle_count, "
                            "cycle_mean FROM evaluation_stats WHERE evaluation_id BETWEEN ? "
                            "AND ?"));
    stmt.Bind(1, rows.front().id).Bind(2, rows.back().id);
    while (true) {
      BBLIB_ASSIGN_OR_RETURN(bool more, stmt.Step());
      if (!more) break;
      auto it = std::lower_bound(rows.begin(), rows.end(), stmt.Int(0),
                                 [](const Row& r, std::int64_t v) { return r.id < v; });
      if (it == rows.end() || it->id != stmt.Int(0)) continue;
      auto feature = features.find(stmt.Int(1));
      if (feature == features.end() || feature->second.first != it->casebase) continue;
      it->features[feature->second.second] = {stmt.Int(2), stmt.Double(3), stmt.Double(4),
                                              stmt.Int(5), stmt.Double(6)};
    }
    for (const Row& row : rows) {
      EncodeFeatureStats(row.features, &blob);
      BBLIB_ASSIGN_OR_RETURN(Statement update,
                             connection->Prepare("UPDATE evaluations SET stats = ? WHERE id = ?"));
      update.BindBlobRef(1, blob).Bind(2, row.id);
      BBLIB_RETURN_IF_ERROR(update.Run());
    }
    after = rows.back().id;
  }
  return connection->Exec("DROP TABLE evaluation_stats;");
}

}  // namespace bblib
