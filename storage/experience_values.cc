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

}  // namespace bblib
