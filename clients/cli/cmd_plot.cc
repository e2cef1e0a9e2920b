// `bblib plot --db FILE [--casebase NAME] --out DIR [--heatmap X,Y] [--setup S] [--source S]`:
// SVG plots of a case base's maturity: a histogram per state feature, box plots of the action and
// the meta features, a coverage heatmap over two state features and the growth curve.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "clients/cli/cli_common.h"
#include "core/maturity_summary.h"
#include "report/plots.h"

namespace bblib::cli {
namespace {

Status Write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.good()) return InvalidArgument("cannot write " + path);
  std::printf("wrote %s\n", path.c_str());
  return Status::Ok();
}

}  // namespace

int RunPlot(const PlotOptions& options) {
  auto store = OpenForRead(options.db.db);
  if (!store.ok()) return Fail(store.status());
  auto schema = (*store)->GetCaseBase(options.casebase);
  if (!schema.ok()) return Fail(schema.status());
  // Heatmap features: by name, default the first two state features.
  std::size_t fx = 0, fy = schema->state.size() > 1 ? 1 : 0;
  if (!options.heatmap.empty()) {
    auto comma = options.heatmap.find(',');
    if (comma == std::string::npos) {
      return Fail(InvalidArgument("--heatmap takes two state features: X,Y", "--heatmap"));
    }
    int x = schema->FindState(options.heatmap.substr(0, comma));
    int y = schema->FindState(options.heatmap.substr(comma + 1));
    if (x < 0 || y < 0) {
      return Fail(Unprocessable("--heatmap names an unknown state feature: " + options.heatmap,
                                "--heatmap"));
    }
    fx = static_cast<std::size_t>(x);
    fy = static_cast<std::size_t>(y);
  }
  EvaluationFilter filter;
  filter.setup = options.setup;
  auto evaluations = (*store)->ListEvaluations(options.casebase, filter);
  if (!evaluations.ok()) return Fail(evaluations.status());
  auto counts = (*store)->Count(options.casebase);
  if (!counts.ok()) return Fail(counts.status());
  auto content = (*store)->Read(options.casebase);
  if (!content.ok()) return Fail(content.status());
  if (content->casebases.empty()) return Fail(NotFound("no case base '" + options.casebase + "'"));
  std::error_code error;
  std::filesystem::create_directories(options.out, error);
  if (error) return Fail(InvalidArgument("cannot create " + options.out + ": " + error.message()));
  // The same selection as `bblib stats --setup --source` (core/maturity_summary.h).
  StatsReport stats =
      BuildStatsReport(*schema, *counts, &content->casebases[0], std::move(*evaluations),
                       {options.setup, options.source}, {}, 400);
  const Maturity& maturity = stats.maturity;
  std::string base = options.out + "/" + options.casebase + "-";
  for (const auto& h : maturity.histograms) {
    Status s =
        Write(base + "histogram-" + h.feature + ".svg", report::HistogramSvg(h, schema->name));
    if (!s.ok()) return Fail(s);
  }
  for (auto kind : {PerformanceKind::kAction, PerformanceKind::kMeta}) {
    Status s = Write(base + "boxplot-" + PerformanceKindName(kind) + ".svg",
                     report::BoxPlotsSvg(*schema, maturity.boxplots, kind));
    if (!s.ok()) return Fail(s);
  }
  Status s =
      Write(base + "coverage-" + schema->state[fx].name + "-" + schema->state[fy].name + ".svg",
            report::CoverageHeatmapSvg(*schema, stats.evaluations, fx, fy));
  if (!s.ok()) return Fail(s);
  s = Write(base + "growth.svg", report::GrowthSvg(stats.growth, schema->name));
  if (!s.ok()) return Fail(s);
  return 0;
}

}  // namespace bblib::cli
