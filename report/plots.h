// SVG plots of a library's maturity (issue 6): a histogram per state feature over its bins,
// box plots of the action and of the meta features (each on its own axis in its unit), a
// coverage heatmap over two state features, and the growth curve. Each plot is a standalone SVG
// document with a title, labelled axes and units. Pure functions, thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/evaluation.h"
#include "core/growth.h"
#include "core/maturity.h"
#include "core/schema.h"

namespace bblib::report {

std::string HistogramSvg(const BinHistogram& histogram, const std::string& casebase);

// The box plots of one kind of performance feature (action or meta), one panel per feature.
std::string BoxPlotsSvg(const Schema& schema, const std::vector<BoxPlot>& boxes,
                        PerformanceKind kind);

// Contributions per (x bin, y bin) of two state features (indices into schema.state).
std::string CoverageHeatmapSvg(const Schema& schema, const std::vector<EvaluationRecord>& evals,
                               std::size_t x_feature, std::size_t y_feature);

std::string GrowthSvg(const std::vector<GrowthPoint>& growth, const std::string& casebase);

}  // namespace bblib::report
