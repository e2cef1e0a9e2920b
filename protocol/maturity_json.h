// JSON form of the maturity statistics (SPEC section 6, docs/maturity.md): {"counts": {...},
// "histograms": [...], "boxplots": [...], "coverage": {...}} and, for a full report, the
// filter, the selection's counts, counts per setup and per source, confidence, the sim-only
// share, action gaps, the most visited contexts and the growth curve; a comparison puts two
// reports side by side. Deterministic; thread-safe.
#pragma once

#include <string>

#include "core/counts.h"
#include "core/maturity.h"
#include "core/maturity_summary.h"
#include "core/schema.h"

namespace bblib {

std::string EncodeMaturityJson(const Schema& schema, const Counts& counts,
                               const Maturity& maturity);

std::string EncodeStatsReportJson(const StatsReport& report);

// {"left": {"label", "stats"}, "right": {"label", "stats"}}.
std::string EncodeStatsComparisonJson(const std::string& left_label, const StatsReport& left,
                                      const std::string& right_label, const StatsReport& right);

}  // namespace bblib
