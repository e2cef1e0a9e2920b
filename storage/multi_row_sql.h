// MultiRowSql: the text of one statement that writes `rows` value tuples at once
// (`INSERT ... VALUES (?, ?), (?, ?) ...`), for the write paths that store one row per feature.
// One statement per experience instead of one per feature saves SQLite's per-statement work
// (bind, step, reset, the VDBE's setup and halt), which dominated the per-row cost.
//
// The texts for 1..kMaxRows tuples are built once, when the (function-local static) object is
// constructed, and live as long as it: Connection's statement cache is keyed by a text's
// address, so each row count is prepared once per connection. Parameters are numbered in
// order: row r (0-based), column c (0-based) is parameter r * columns + c + 1.
//
// Thread-safety: immutable after construction (safe to share). Callers with more than
// kMaxRows rows write them in chunks.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>

#include "storage/sqlite_connection.h"

namespace bblib {

class MultiRowSql {
 public:
  static constexpr std::size_t kMaxRows = 32;

  // `head` up to and including VALUES, one `tuple` such as "(?, ?, ?)" with `columns`
  // parameters, and a `tail` after the last tuple (an ON CONFLICT clause, or empty).
  MultiRowSql(const std::string& head, const std::string& tuple, int columns,
              const std::string& tail)
      : columns_(columns) {
    std::string tuples;
    for (std::size_t rows = 1; rows <= kMaxRows; ++rows) {
      tuples += (rows == 1 ? "" : ", ") + tuple;
      texts_[rows] = head + " " + tuples + (tail.empty() ? "" : " " + tail);
    }
  }

  // The statement for `rows` tuples, 1 <= rows <= kMaxRows.
  const char* Get(std::size_t rows) const { return texts_[rows].c_str(); }
  // The parameter index of column `column` of row `row` (both 0-based).
  int Parameter(std::size_t row, int column) const {
    return static_cast<int>(row) * columns_ + column + 1;
  }

 private:
  int columns_;
  std::array<std::string, kMaxRows + 1> texts_;
};

// Writes `rows` rows with `sql`, in statements of up to kMaxRows tuples; `bind_row(stmt, r, i)`
// binds tuple r (0-based within its statement) to item i (0-based overall).
template <typename BindRow>
Status WriteRows(Connection* connection, const MultiRowSql& sql, std::size_t rows,
                 BindRow bind_row) {
  for (std::size_t start = 0; start < rows; start += MultiRowSql::kMaxRows) {
    std::size_t count = std::min(MultiRowSql::kMaxRows, rows - start);
    BBLIB_ASSIGN_OR_RETURN(Statement stmt, connection->Prepare(sql.Get(count)));
    for (std::size_t r = 0; r < count; ++r) bind_row(stmt, r, start + r);
    BBLIB_RETURN_IF_ERROR(stmt.Run());
  }
  return Status::Ok();
}

}  // namespace bblib
