// The maturity routes of the HTTP API and the dashboard (issue 6, docs/maturity.md):
// GET /v1/casebases/{cb}/stats (filters setup, source; min_n, top), GET
// /v1/casebases/{cb}/plots/{name} (SVG plots drawn by report/), and the dashboard page with its
// script and style sheet, embedded in the binary at build time from server/dashboard/.
// Read-only; thread-safe as the Service is. Bad parameters are kInvalidArgument naming them.
#pragma once

#include <string>

#include "server/http_router.h"
#include "server/http_routes.h"

namespace bblib {

class Service;

RouteReply StatsRoute(Service& service, const std::string& casebase, const ParamGetter& param);

// name: growth.svg, boxplot-action.svg, boxplot-meta.svg, coverage.svg (?x=&y= two state
// features, default the first two) or histogram-<state feature>.svg.
RouteReply PlotRoute(Service& service, const std::string& casebase, const std::string& name,
                     const ParamGetter& param);

// kDashboard (/), kDashboardScript (/dashboard.js), kDashboardStyle (/dashboard.css).
RouteReply DashboardAssetRoute(RouteId route);

// The security headers of every response: the dashboard's Content-Security-Policy (scripts,
// styles and requests to this origin only, no framing) and friends.
const std::vector<std::pair<std::string, std::string>>& SecurityHeaders();

}  // namespace bblib
