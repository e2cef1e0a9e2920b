// The text report of a case base's maturity (`bblib stats`, docs/maturity.md): counts, counts
// per setup and source, a text histogram per state feature, box-plot tables of the action and
// of the meta features, coverage, confidence, the sim-only share, action gaps, the most visited
// contexts and the growth; and two reports side by side. Pure functions, thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/maturity_summary.h"

namespace bblib::report {

// `title`: the first line ("library <uuid>, case base hexapod").
std::string StatsReportText(const StatsReport& report, const std::string& title);

// One row per figure, the two reports in two columns.
std::string StatsComparisonText(const std::string& left_label, const StatsReport& left,
                                const std::string& right_label, const StatsReport& right);

// Rows as an aligned text table: the first row is the header, underlined; numeric cells are
// right-aligned.
std::string TextTable(const std::vector<std::vector<std::string>>& rows);

// "%.4g" and "%.<digits>f" as strings.
std::string Short(double value);
std::string Fixed(double value, int digits);

}  // namespace bblib::report
