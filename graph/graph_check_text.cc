// The text and Status forms of a GraphCheckReport, and the `--input NAME=LO:HI` parser.
#include <cmath>
#include <cstdlib>

#include "graph/interval_analysis.h"

namespace bblib {

Status GraphCheckStatus(const GraphCheckReport& report,
                        const std::map<std::string, Interval>& declared_outputs) {
  if (!report.ok()) {
    const Singularity& s = report.singularities.front();
    std::size_t more = report.singularities.size() - 1;
    return Unprocessable("possible " + std::string(SingularityKindName(s.kind)) + " at node '" +
                         s.node + "': " + s.message +
                         (more > 0 ? " (and " + std::to_string(more) + " more)" : ""))
        .With("node", s.node)
        .With("kind", SingularityKindName(s.kind));
  }
  for (const auto& [name, declared] : declared_outputs) {
    const Interval* range = nullptr;
    for (const auto& [output, value] : report.outputs) {
      if (output == name) range = &value;
    }
    if (range == nullptr) {
      return Unprocessable("a range is declared for '" + name + "', which is no OUTPUT node",
                           "/outputs/" + name)
          .With("output", name);
    }
    if (range->lo < declared.lo || range->hi > declared.hi || range->nan ||
        (range->infinite && !declared.Bounded())) {
      return Unprocessable("output '" + name + "' can reach " + range->ToString() +
                               ", outside its declared range " + declared.ToString(),
                           "/outputs/" + name)
          .With("output", name);
    }
  }
  return Status::Ok();
}

std::string RenderGraphCheck(const GraphCheckReport& report) {
  std::string out = "inputs:\n";
  for (const auto& [name, range] : report.inputs) {
    bool unbounded = false;
    for (const auto& u : report.unbounded_inputs) unbounded = unbounded || u == name;
    out += "  " + name + " " + (unbounded ? "unbounded (no range given)" : "in " + range.ToString()) +
           "\n";
  }
  out += "outputs:\n";
  for (const auto& [name, range] : report.outputs) out += "  " + name + " in " + range.ToString() + "\n";
  for (const auto& name : report.widened) {
    out += "note: the recurrent range of " + name + " grows without bound; widened to +-inf\n";
  }
  if (report.ok()) return out + "ok: no singularities\n";
  out += "singularities:\n";
  for (const auto& s : report.singularities) {
    out += "  " + s.node + " (id " + std::to_string(s.id) + ", " + s.type + ") " +
           SingularityKindName(s.kind) + ": " + s.message + "\n";
  }
  std::size_t n = report.singularities.size();
  return out + "FAILED: " + std::to_string(n) + " possible singularit" + (n == 1 ? "y" : "ies") +
         "\n";
}

Result<std::pair<std::string, Interval>> ParseInputRange(std::string_view text) {
  std::size_t eq = text.rfind('=');
  if (eq == std::string_view::npos || eq == 0) {
    return InvalidArgument("expected NAME=LO:HI, got '" + std::string(text) + "'", "/input");
  }
  std::string name(text.substr(0, eq));
  std::string range(text.substr(eq + 1));
  auto number = [](const std::string& s, double* out) {
    if (s.empty()) return false;
    char* end = nullptr;
    *out = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && !std::isnan(*out);
  };
  // The separator is the first ':' that is not the sign of the high end.
  std::size_t colon = range.find(':', 1);
  double lo = 0;
  double hi = 0;
  bool parsed = colon == std::string::npos
                    ? number(range, &lo) && (hi = lo, true)
                    : number(range.substr(0, colon), &lo) && number(range.substr(colon + 1), &hi);
  if (!parsed) {
    return InvalidArgument("expected NAME=LO:HI with numbers, got '" + std::string(text) + "'",
                           "/inputs/" + name);
  }
  if (lo > hi) {
    return InvalidArgument("the range of '" + name + "' needs lo <= hi", "/inputs/" + name);
  }
  return std::make_pair(name, Interval::Of(lo, hi));
}

}  // namespace bblib
