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

// The security headers of the documents a browser renders (IsDocumentRoute: the dashboard's
// page, script and style, the plots): the dashboard's Content-Security-Policy (scripts, styles
// and requests to this origin only, no framing), nosniff, X-Frame-Options for browsers without
// frame-ancestors, no referrer, same-origin resources only.
const std::vector<std::pair<std::string, std::string>>& SecurityHeaders();

// The security headers of every other response (the API's JSON, /metrics, errors and unknown
// routes): nothing may load or frame it (`default-src 'none'; frame-ancestors 'none'`, stricter
// than the documents' policy, since an answer needs nothing), nosniff (a browser never renders
// it as markup), same-origin resources only (no cross-origin no-cors read). X-Frame-Options and
// Referrer-Policy are left out: an answer that is never rendered has nothing to frame and no
// link or subresource to send a referrer to (OWASP's REST Security Cheat Sheet; docs/server.md
// "Security headers"). Five fewer header lines of about 250 bytes on every API answer.
const std::vector<std::pair<std::string, std::string>>& ApiSecurityHeaders();

// Whether the route serves a document a browser renders (SecurityHeaders) rather than an API
// answer (ApiSecurityHeaders).
bool IsDocumentRoute(RouteId route);

}  // namespace bblib
