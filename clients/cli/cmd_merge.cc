// `bblib merge --into OUT A B ...`: every input is opened read-only and checked first, then all
// are applied to OUT in one transaction (OUT is unchanged on any failure), and a table of sizes
// per input and for the result is printed, as the paper's comparison of libraries.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include "clients/cli/cli_common.h"

namespace bblib::cli {
namespace {

// Sizes of every case base of a library, as table rows labelled `label`.
Status AddSizeRows(Store& store, const std::string& label,
                   std::vector<std::vector<std::string>>* rows) {
  BBLIB_ASSIGN_OR_RETURN(auto casebases, store.ListCaseBases());
  for (const auto& schema : casebases) {
    BBLIB_ASSIGN_OR_RETURN(Counts counts, store.Count(schema.name));
    std::vector<std::string> row = {label, schema.name};
    auto cells = CountCells(counts);
    row.insert(row.end(), cells.begin(), cells.end());
    rows->push_back(std::move(row));
  }
  return Status::Ok();
}

}  // namespace

int RunMerge(const MergeOptions& options) {
  std::vector<std::vector<std::string>> rows = {{"library", "case base", "behaviors",
                                                 "configurations", "contexts", "evaluations",
                                                 "experiences", "aggregates"}};
  // Read and check every input before touching OUT.
  std::vector<LibraryContent> contents;
  for (const auto& input : options.inputs) {
    if (std::filesystem::exists(options.into) && std::filesystem::exists(input) &&
        std::filesystem::equivalent(options.into, input)) {
      return Fail(InvalidArgument("input " + input + " is the output library"));
    }
    auto store = OpenForRead(input);
    if (!store.ok()) return Fail(store.status().Prefixed("input " + input));
    Status sized = AddSizeRows(**store, input, &rows);
    if (!sized.ok()) return Fail(sized.Prefixed("input " + input));
    auto content = (*store)->Read("");
    if (!content.ok()) return Fail(content.status().Prefixed("input " + input));
    contents.push_back(std::move(content).value());
  }
  // A new OUT is built under a temporary name and renamed once complete, so a failed merge
  // leaves no file behind; an existing OUT (or a database URL) is changed in one transaction
  // or not at all.
  bool existed = IsDatabaseUrl(options.into) || std::filesystem::exists(options.into);
  std::string target = existed ? options.into : options.into + ".merging";
  auto remove_target = [&] {
    std::error_code ignored;
    for (const char* suffix : {"", "-wal", "-shm", ".lock"}) {
      std::filesystem::remove(target + suffix, ignored);
    }
  };
  if (!existed) remove_target();
  DbOptions out_db;
  out_db.db = target;
  out_db.sync = options.sync;
  auto out = OpenForWrite(out_db, /*create=*/true);
  if (!out.ok()) {
    if (!existed) remove_target();
    return Fail(out.status().Prefixed("output " + options.into));
  }
  if (existed) {
    Status sized = AddSizeRows(**out, options.into + " (before)", &rows);
    if (!sized.ok()) return Fail(sized);
  }
  std::vector<std::string> renames;
  std::int64_t duplicates = 0;
  std::function<Status(Store&)> apply_all = [&](Store& store) -> Status {
    for (std::size_t i = 0; i < contents.size(); ++i) {
      auto report = store.Apply(contents[i]);
      if (!report.ok()) return report.status().Prefixed("merging " + options.inputs[i]);
      duplicates += report->duplicates;
      for (const auto& rename : report->renames) {
        renames.push_back(options.inputs[i] + ": " + rename);
      }
    }
    return Status::Ok();
  };
  auto batch = (*out)->WriteBatch({apply_all});
  Status merged = !batch.ok() ? batch.status() : (*batch)[0];
  if (merged.ok()) merged = AddSizeRows(**out, options.into + " (merged)", &rows);
  out->reset();  // close the library before renaming or removing it
  if (!merged.ok()) {
    if (!existed) remove_target();
    return Fail(merged);
  }
  if (!existed) {
    std::error_code error;
    std::filesystem::rename(target, options.into, error);
    std::filesystem::remove(target + ".lock", error);
    if (!std::filesystem::exists(options.into)) {
      return Fail(Internal("cannot rename " + target + " to " + options.into));
    }
  }
  std::fputs(RenderTable(rows).c_str(), stdout);
  std::printf("%lld contributions were already in %s and were not counted again\n",
              static_cast<long long>(duplicates), options.into.c_str());
  for (const auto& rename : renames) std::printf("renamed %s\n", rename.c_str());
  return 0;
}

}  // namespace bblib::cli
