// Helpers shared by the CLI commands: opening libraries for reading or writing, text tables.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "clients/cli/commands.h"
#include "storage/store.h"

namespace bblib::cli {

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

// A plain text table: the first row is the header; numeric-looking cells align right.
std::string RenderTable(const std::vector<std::vector<std::string>>& rows);

// Counts of a case base as table cells: behaviors, configurations, contexts, evaluations,
// experiences, aggregates.
std::vector<std::string> CountCells(const Counts& counts);

}  // namespace bblib::cli
