// Helpers shared by the WriteQueue tests on a real library file.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "server/write_queue.h"
#include "tests/storage/store_fixtures.h"

namespace bblib::testing {

// An operation that records experience `e` (one per call); its Status is the op's, and an
// experience that was not stored as new is an error.
inline WriteQueue::Operation RecordOne(Experience e) {
  return [e = std::move(e)](Store& store) -> Status {
    auto report = store.RecordExperiences("hexapod", {e});
    if (!report.ok()) return report.status();
    return report->stored == 1 ? Status::Ok() : Internal("not stored");
  };
}

// The hexapod experiences stored in the library at `path` (opened anew; -1 on an error).
inline std::int64_t StoredExperiences(const std::string& path) {
  auto store = MustOpen(path);
  auto counts = store->Count("hexapod");
  EXPECT_TRUE(counts.ok());
  return counts.ok() ? counts->experiences : -1;
}

}  // namespace bblib::testing
