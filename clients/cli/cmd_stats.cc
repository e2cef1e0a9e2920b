// `bblib stats`: counts, a text histogram per state feature over its bins, the evaluation means'
// min, quartiles and max per performance feature, and the coverage of the context bins.
#include <algorithm>
#include <cstdio>

#include "clients/cli/cli_common.h"
#include "core/canonical.h"
#include "core/maturity.h"
#include "protocol/maturity_json.h"

namespace bblib::cli {
namespace {

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

// Significant digits that keep small and large means readable.
std::string Short(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.4g", value);
  return buffer;
}

std::string HistogramText(const BinHistogram& h) {
  std::size_t first = h.experiences.size(), last = 0;
  std::int64_t peak = 0;
  for (std::size_t b = 0; b < h.experiences.size(); ++b) {
    if (h.experiences[b] > 0) {
      first = std::min(first, b);
      last = std::max(last, b);
      peak = std::max(peak, h.experiences[b]);
    }
  }
  std::string out = h.feature + " [" + h.unit + "]";
  if (peak == 0) return out + ": no evaluations\n";
  out += ", bins " + std::to_string(first) + ".." + std::to_string(last) + " of 0.." +
         std::to_string(h.experiences.size() - 1) + " (experiences, evaluations):\n";
  for (std::size_t b = first; b <= last; ++b) {
    auto width = static_cast<std::size_t>(
        (40 * h.experiences[b] + peak - 1) / peak);  // ceil, so any count shows
    char label[64];
    std::snprintf(label, sizeof(label), "  %9s  ", Short(h.centers[b]).c_str());
    out += label + std::string(width, '#') + std::string(40 - width, ' ') + " " +
           std::to_string(h.experiences[b]) + ", " + std::to_string(h.evaluations[b]) + "\n";
  }
  if (h.lacking > 0) out += "  (" + std::to_string(h.lacking) + " evaluations lack it)\n";
  return out;
}

}  // namespace

int RunStats(const StatsOptions& options) {
  if (!options.db.server.empty()) return RunRemoteStats(options);
  auto store = OpenForRead(options.db.db);
  if (!store.ok()) return Fail(store.status());
  auto schema = (*store)->GetCaseBase(options.casebase);
  if (!schema.ok()) return Fail(schema.status());
  auto counts = (*store)->Count(options.casebase);
  if (!counts.ok()) return Fail(counts.status());
  EvaluationFilter filter;
  filter.setup = options.setup;
  auto evaluations = (*store)->ListEvaluations(options.casebase, filter);
  if (!evaluations.ok()) return Fail(evaluations.status());
  PrintStats((*store)->uuid(), *schema, *counts, *evaluations, options);
  return 0;
}

void PrintStats(const std::string& uuid, const Schema& schema, const Counts& counts,
                const std::vector<EvaluationRecord>& evaluations,
                const StatsOptions& options) {
  Maturity maturity = ComputeMaturity(schema, evaluations);
  if (options.json) {
    std::fputs(EncodeMaturityJson(schema, counts, maturity).c_str(), stdout);
    std::fputs("\n", stdout);
    return;
  }
  std::string out = "library " + uuid + ", case base " + options.casebase;
  if (!options.setup.empty()) out += ", setup " + options.setup;
  out += "\n\n";
  out += RenderTable({{"behaviors", "configurations", "contexts", "evaluations", "experiences",
                       "aggregates", "failures"},
                      [&] {
                        auto cells = CountCells(counts);
                        cells.push_back(std::to_string(counts.failures));
                        return cells;
                      }()});
  if (!options.setup.empty()) {
    out += "(" + std::to_string(evaluations.size()) + " evaluations of setup " + options.setup +
           " below)\n";
  }
  out += "\nState histograms (contributions per bin):\n";
  for (const auto& h : maturity.histograms) out += HistogramText(h);
  out += "\nPerformance (evaluation means):\n";
  std::vector<std::vector<std::string>> rows = {
      {"feature", "kind", "unit", "n", "min", "q1", "median", "q3", "max", "outliers"}};
  for (const auto& box : maturity.boxplots) {
    if (box.count == 0) {
      rows.push_back({box.feature, PerformanceKindName(box.kind), box.unit, "0", "", "", "", "",
                      "", ""});
      continue;
    }
    rows.push_back({box.feature, PerformanceKindName(box.kind), box.unit,
                    std::to_string(box.count), Short(box.min), Short(box.q1), Short(box.median),
                    Short(box.q3), Short(box.max), std::to_string(box.outliers.size())});
  }
  out += RenderTable(rows);
  out += "\nCoverage of the context bins:\n";
  std::vector<std::vector<std::string>> cover = {{"feature", "visited", "bins", "share"}};
  for (const auto& c : maturity.coverage.features) {
    cover.push_back({c.feature, std::to_string(c.visited), std::to_string(c.bins),
                     Fixed(100.0 * static_cast<double>(c.visited) / static_cast<double>(c.bins), 1) + "%"});
  }
  cover.push_back({"joint", std::to_string(maturity.coverage.visited_contexts),
                   Fixed(maturity.coverage.joint_bins, 0),
                   Fixed(100.0 * maturity.coverage.joint_ratio(), 3) + "%"});
  out += RenderTable(cover);
  std::fputs(out.c_str(), stdout);
}

}  // namespace bblib::cli
