// `bblib stats`: the maturity report of a case base (report/stats_text.h) or its JSON
// (protocol/maturity_json.h), filtered by setup and source, or two of them side by side
// (--compare FILE: another library; --compare-source S: another source of the same library).
#include <cstdio>

#include "clients/cli/cli_common.h"
#include "core/maturity_summary.h"
#include "protocol/maturity_json.h"
#include "report/stats_text.h"

namespace bblib::cli {
namespace {

SummaryOptions Summary(const StatsOptions& options) {
  SummaryOptions s;
  s.min_n = options.min_n;
  s.top_contexts = options.top;
  return s;
}

struct Built {
  std::string uuid;
  StatsReport report;
};

// The report of one library file under one filter.
Result<Built> BuildLocal(const std::string& db, const std::string& casebase,
                         const MaturityFilter& filter, const StatsOptions& options) {
  BBLIB_ASSIGN_OR_RETURN(auto store, OpenForRead(db));
  BBLIB_ASSIGN_OR_RETURN(Schema schema, store->GetCaseBase(casebase));
  BBLIB_ASSIGN_OR_RETURN(Counts counts, store->Count(casebase));
  EvaluationFilter evaluation_filter;
  evaluation_filter.setup = filter.setup;
  BBLIB_ASSIGN_OR_RETURN(auto evaluations, store->ListEvaluations(casebase, evaluation_filter));
  BBLIB_ASSIGN_OR_RETURN(LibraryContent content, store->Read(casebase));
  if (content.casebases.empty()) return NotFound("no case base '" + casebase + "'");
  Built built;
  built.uuid = store->uuid();
  built.report = BuildStatsReport(schema, counts, &content.casebases[0], std::move(evaluations),
                                  filter, Summary(options));
  return built;
}

void Print(const std::string& text) {
  std::fputs(text.c_str(), stdout);
  if (!text.empty() && text.back() != '\n') std::fputs("\n", stdout);
}

}  // namespace

int RunStats(const StatsOptions& options) {
  if (!options.compare.empty() && !options.compare_source.empty()) {
    return Fail(InvalidArgument("give --compare or --compare-source, not both", "--compare"));
  }
  if (options.min_n < 1) return Fail(InvalidArgument("--min-n must be at least 1", "--min-n"));
  if (!options.db.server.empty()) {
    if (!options.source.empty() || !options.compare.empty() || !options.compare_source.empty()) {
      return Fail(InvalidArgument(
          "--source, --compare and --compare-source read the library file (--db); a server "
          "answers GET /v1/casebases/{cb}/stats?source=NAME",
          "--server"));
    }
    return RunRemoteStats(options);
  }
  MaturityFilter filter{options.setup, options.source};
  auto left = BuildLocal(options.db.db, options.casebase, filter, options);
  if (!left.ok()) return Fail(left.status());
  if (options.compare.empty() && options.compare_source.empty()) {
    Print(options.json
              ? EncodeStatsReportJson(left->report)
              : report::StatsReportText(
                    left->report, "library " + left->uuid + ", case base " + options.casebase));
    return 0;
  }
  bool libraries = !options.compare.empty();
  std::string left_label =
      libraries ? options.db.db
                : (options.source.empty() ? "all sources" : "source " + options.source);
  std::string right_label = libraries ? options.compare : "source " + options.compare_source;
  auto right = libraries ? BuildLocal(options.compare, options.casebase, filter, options)
                         : BuildLocal(options.db.db, options.casebase,
                                      {options.setup, options.compare_source}, options);
  if (!right.ok()) return Fail(right.status());
  Print(options.json
            ? EncodeStatsComparisonJson(left_label, left->report, right_label, right->report)
            : report::StatsComparisonText(left_label, left->report, right_label, right->report));
  return 0;
}

void PrintStats(const std::string& uuid, const Schema& schema, const Counts& counts,
                const std::vector<EvaluationRecord>& evaluations, const StatsOptions& options) {
  StatsReport r =
      BuildStatsReport(schema, counts, nullptr, evaluations, {options.setup, ""}, Summary(options));
  Print(options.json
            ? EncodeStatsReportJson(r)
            : report::StatsReportText(r, "library " + uuid + ", case base " + options.casebase));
}

}  // namespace bblib::cli
