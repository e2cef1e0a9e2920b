// Helpers shared by the CLI commands: opening libraries for reading or writing, text tables.
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "clients/cli/commands.h"
#include "storage/store.h"

namespace bblib::cli {

// True for a database URL (postgresql://...), which names no file to check or rename.
bool IsDatabaseUrl(const std::string& location);

// Opens (creating when `create`) a library for writing, holding its writer lock so that a
// running server is not written behind its back.
Result<std::unique_ptr<Store>> OpenForWrite(const DbOptions& db, bool create);
// Opens an existing library read-only (works while a server holds it).
Result<std::unique_ptr<Store>> OpenForRead(const std::string& path);

// The text (or JSON) report of `bblib stats`, for a library file or a server.
void PrintStats(const std::string& uuid, const Schema& schema, const Counts& counts,
                const std::vector<EvaluationRecord>& evaluations, const StatsOptions& options);

// The commands' --server variants (cmd_remote.cc), through the C++ client.
int RunRemoteStats(const StatsOptions& options);
int RunRemoteImport(const ImportOptions& options);
int RunRemoteExport(const ExportOptions& options);
int RunRemoteForget(const ForgetOptions& options);
int RunRemoteQuery(const QueryOptions& options);

// Prints what an import added. `Report` is the store's ApplyReport or the client's ImportResult
// (the same fields); `where` is "" or " on <server>".
template <typename Report>
void PrintImportReport(const ImportOptions& options, const std::string& where,
                       const Report& report) {
  std::printf(
      "imported %zu file(s) into %s%s: %lld behaviors, %lld configurations, %lld contexts, "
      "%lld evaluations, %lld experiences, %lld imported evaluations added; %lld already known\n",
      options.files.size(), options.casebase.c_str(), where.c_str(),
      static_cast<long long>(report.behaviors_added),
      static_cast<long long>(report.configurations_added),
      static_cast<long long>(report.contexts_added),
      static_cast<long long>(report.evaluations_added),
      static_cast<long long>(report.experiences_added),
      static_cast<long long>(report.aggregates_added),
      static_cast<long long>(report.duplicates));
  for (const auto& rename : report.renames) std::printf("renamed %s\n", rename.c_str());
}

// Writes `text` to `path` atomically (temporary file and rename), or to stdout for "".
Status WriteOutput(const std::string& path, const std::string& text);

// The whole text of a file, or of standard input for "-".
Result<std::string> ReadInput(const std::string& path);

// A plain text table: the first row is the header; numeric-looking cells align right.
std::string RenderTable(const std::vector<std::vector<std::string>>& rows);

// Counts of a case base as table cells: behaviors, configurations, contexts, evaluations,
// experiences, aggregates.
std::vector<std::string> CountCells(const Counts& counts);

}  // namespace bblib::cli
