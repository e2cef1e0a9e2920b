#include "sim_runner/server_chooser.h"

#include <algorithm>

#include "clients/cpp/client.h"

namespace bblib::sim {
namespace {
constexpr double kTopSpeed = 150;  // mm/s, the follower's top speed
}  // namespace

Result<std::unique_ptr<ServerChooser>> ServerChooser::Open(const std::string& url,
                                                           const std::string& token,
                                                           Decision fallback,
                                                           ServerChooserOptions options) {
  client::ClientOptions client_options;
  client_options.url = url;
  client_options.token = token;
  client_options.read_token = token;
  BBLIB_ASSIGN_OR_RETURN(std::unique_ptr<client::Client> c, client::Client::Create(client_options));
  BBLIB_ASSIGN_OR_RETURN(Schema schema, c->GetCaseBase(options.casebase));
  BBLIB_RETURN_IF_ERROR(options.weights.CheckAgainst(schema));
  BBLIB_ASSIGN_OR_RETURN(std::vector<client::CaseBaseInfo> infos, c->ListCaseBases());
  std::int64_t experiences = 0;
  for (const client::CaseBaseInfo& info : infos)
    if (info.name == options.casebase) experiences = info.counts.experiences;
  std::unique_ptr<ServerChooser> out(
      new ServerChooser(std::move(c), std::move(schema), std::move(options), std::move(fallback)));
  out->experiences_at_open_ = experiences;
  return out;
}

ServerChooser::ServerChooser(std::unique_ptr<client::Client> client, Schema schema,
                             ServerChooserOptions options, Decision fallback)
    : client_(std::move(client)),
      schema_(std::move(schema)),
      options_(std::move(options)),
      current_(std::move(fallback)) {}

ServerChooser::~ServerChooser() = default;

double ServerChooser::SpeedTargetOf(const CycleContext& c) const {
  if (options_.speed_target == SpeedTarget::kCommand) return c.command.vx_mm_s;
  // The follower commands min(150, SpeedX) cos(heading error): undo the pattern's cap.
  const double cap = std::min(kTopSpeed, current_.params.speed_x_mm_s);
  return cap > 1e-6 ? c.command.vx_mm_s * kTopSpeed / cap : kTopSpeed;
}

Decision ServerChooser::Choose(const CycleContext& c) {
  QueryRequest q;
  const double state[] = {c.ahead.step_hazard, c.ahead.slope_x, c.ahead.slope_y, c.ahead.roughness};
  const char* names[] = {"step_hazard", "slope_x", "slope_y", "roughness"};
  for (int i = 0; i < 4; ++i) {
    const int f = schema_.FindState(names[i]);
    if (f < 0) continue;
    auto w = options_.weights.state.find(names[i]);
    const double weight = w != options_.weights.state.end() ? w->second : schema_.state[f].weight;
    q.state.push_back({static_cast<std::size_t>(f), state[i], weight});
  }
  // Action features target the command of the moving robot (before the first cycle, the
  // follower's top speed) and the current pattern's posture; meta features their optimum.
  const GaitParams& p = current_.params;
  for (const auto& [name, weight] : options_.weights.task) {
    const int f = schema_.FindPerformance(name);
    if (f < 0 || weight <= 0) continue;
    std::optional<double> value;
    if (name == "velocity_x")
      value = c.cycle == 0 ? kTopSpeed : SpeedTargetOf(c);
    else if (name == "velocity_y")
      value = c.command.vy_mm_s;
    else if (name == "turn_rate")
      value = c.command.turn_deg_s;
    else if (name == "body_height")
      value = p.body_height_m * 1000;
    else if (name == "body_width")
      value = 2 * p.leg_width_m * 1000;
    else if (schema_.performance[f].kind == PerformanceKind::kAction)
      continue;  // no target
    q.task.push_back({static_cast<std::size_t>(f), value, weight});
  }
  q.setups = options_.setups;
  q.seed = static_cast<std::uint64_t>(c.cycle);
  Result<Answer> a = client_->Query(options_.casebase, schema_, q);
  if (!a.ok() || !a->choice.has_value()) {
    ++misses_;
    last_reason_ = a.ok() ? a->reason : a.status().ToString();
    return current_;
  }
  ParameterMap parameters(a->choice->parameters.begin(), a->choice->parameters.end());
  Result<GaitParams> params = GaitParamsFromParameters(parameters);
  if (!params.ok()) {
    ++misses_;
    last_reason_ = params.status().ToString();
    return current_;
  }
  current_ = {a->choice->configuration.value_or("average"), *params};
  return current_;
}

}  // namespace bblib::sim
