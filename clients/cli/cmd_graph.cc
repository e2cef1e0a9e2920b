// `bblib check-graph FILE --input NAME=LO:HI ...`: interval analysis of a Bagel graph on the
// file's declared ranges (its `ranges:` key, protocol/graph_ranges.h), each --input overriding
// the declaration of its INPUT; declared OUTPUT ranges are checked too. Exit code
// 0 when no singularity is possible on the given ranges, 3 when some is (so scripts can tell a
// flagged graph from a broken command), 1 on errors.
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "clients/cli/commands.h"
#include "graph/interval_analysis.h"
#include "protocol/bagel_yaml.h"
#include "protocol/graph_ranges.h"

namespace bblib::cli {

int RunCheckGraph(const CheckGraphOptions& options) {
  std::ifstream in(options.file, std::ios::binary);
  if (!in.good()) return Fail(NotFound("cannot read " + options.file));
  std::ostringstream text;
  text << in.rdbuf();
  auto graph = ParseBagelGraph(text.str(), options.file);
  if (!graph.ok()) return Fail(graph.status());
  auto declared = ParseDeclaredRanges(text.str(), options.file);
  if (!declared.ok()) return Fail(declared.status());
  std::map<std::string, Interval> ranges = declared->inputs;
  for (const auto& input : options.inputs) {
    auto range = ParseInputRange(input);
    if (!range.ok()) return Fail(range.status().Prefixed("--input " + input));
    ranges[range->first] = range->second;
  }
  auto report = CheckGraph(*graph, ranges);
  if (!report.ok()) return Fail(report.status().Prefixed(options.file));
  std::fputs(RenderGraphCheck(*report).c_str(), stdout);
  if (!report->ok()) return 3;
  Status outputs = GraphCheckStatus(*report, declared->outputs);
  if (!outputs.ok()) {
    std::printf("FAILED: %s\n", outputs.message().c_str());
    return 3;
  }
  return 0;
}

}  // namespace bblib::cli
