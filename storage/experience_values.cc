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

std::string CorruptExperience(const std::string& display, const std::string& origin,
                              const std::string& experience_id) {
  return display + ": experience '" + experience_id + "' (origin " + origin + ")";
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

}  // namespace bblib
