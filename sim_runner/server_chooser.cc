#include "sim_runner/server_chooser.h"

#include "clients/cpp/client.h"

namespace bblib::sim {

Result<std::unique_ptr<ServerChooser>> ServerChooser::Open(const std::string& url,
                                                           const std::string& token,
                                                           Decision fallback,
                                                           const std::string& casebase) {
  client::ClientOptions options;
  options.url = url;
  options.token = token;
  options.read_token = token;
  BBLIB_ASSIGN_OR_RETURN(std::unique_ptr<client::Client> c, client::Client::Create(options));
  BBLIB_ASSIGN_OR_RETURN(Schema schema, c->GetCaseBase(casebase));
  return std::unique_ptr<ServerChooser>(
      new ServerChooser(std::move(c), std::move(schema), casebase, std::move(fallback)));
}

ServerChooser::ServerChooser(std::unique_ptr<client::Client> client, Schema schema,
                             std::string casebase, Decision fallback)
    : client_(std::move(client)),
      schema_(std::move(schema)),
      casebase_(std::move(casebase)),
      current_(std::move(fallback)) {}

ServerChooser::~ServerChooser() = default;

Decision ServerChooser::Choose(const CycleContext& c) {
  QueryRequest q;
  const double state[] = {c.ahead.step_hazard, c.ahead.slope_x, c.ahead.slope_y,
                          c.ahead.roughness};
  const char* names[] = {"step_hazard", "slope_x", "slope_y", "roughness"};
  for (int i = 0; i < 4; ++i) {
    const int f = schema_.FindState(names[i]);
    if (f >= 0) q.state.push_back({static_cast<std::size_t>(f), state[i], schema_.state[f].weight});
  }
  auto task = [&](const char* name, std::optional<double> value, double weight) {
    const int f = schema_.FindPerformance(name);
    if (f >= 0) q.task.push_back({static_cast<std::size_t>(f), value, weight});
  };
  // The command of a moving robot; before the first cycle, the follower's top speed.
  task("velocity_x", c.cycle == 0 ? 150.0 : c.command.vx_mm_s, 1.0);
  task("turn_rate", c.command.turn_deg_s, 1.0);
  task("velocity_y", 0.0, 0.2);
  task("dsa", std::nullopt, 0.1);
  task("epd", std::nullopt, 0.1);
  q.setups = {"sim", "real"};
  q.seed = static_cast<std::uint64_t>(c.cycle);
  Result<Answer> a = client_->Query(casebase_, schema_, q);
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
