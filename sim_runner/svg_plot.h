// Pictures of a run as SVG text: the plan view (course elements shaded by height, the path,
// the robot's track coloured by configuration with a legend, the failure point) and the
// per-cycle feature plot over the distance along the path (state features and the main
// performance features in stacked panels). Pure functions, thread-safe.
#pragma once

#include <string>
#include <vector>

#include "sim_runner/course.h"
#include "sim_runner/simulation.h"

namespace bblib::sim {

std::string PlanViewSvg(const Course& course, const RunResult& run, const std::string& title);
std::string FeaturePlotSvg(const RunResult& run, const std::string& title);

// Writes text to a file; Unavailable naming the path when it cannot.
Status WriteTextFile(const std::string& path, const std::string& text);

}  // namespace bblib::sim
