#include "core/experience.h"

#include <cctype>
#include <cmath>

#include "core/canonical.h"
#include "core/sha256.h"

namespace bblib {

const char* OutcomeName(Outcome outcome) { return outcome == Outcome::kOk ? "ok" : "failure"; }

Status ValidateSetup(const std::string& setup, const std::string& field) {
  if (setup.empty() || setup.size() > 100) {
    return Unprocessable("a setup is 1 to 100 bytes, such as real, sim or sim:ode-v1", field);
  }
  for (char c : setup) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
          c == ':')) {
      return Unprocessable("a setup uses letters, digits and _-.: only", field);
    }
  }
  if (setup.front() == ':' || setup.back() == ':') {
    return Unprocessable("a setup does not start or end with ':'", field);
  }
  return Status::Ok();
}

bool SetupMatches(const std::string& filter, const std::string& admitted) {
  if (admitted == filter) return true;
  return admitted.size() > filter.size() && admitted.compare(0, filter.size(), filter) == 0 &&
         admitted[filter.size()] == ':';
}

namespace {

Status ValidateId(const std::string& id, const char* what, const std::string& field,
                  bool required) {
  if (id.empty()) {
    return required ? Unprocessable(std::string(what) + " is required", field) : Status::Ok();
  }
  if (id.size() > 200) return Unprocessable(std::string(what) + " is at most 200 bytes", field);
  for (char c : id) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return Unprocessable(std::string(what) + " may not contain control characters", field);
    }
  }
  return Status::Ok();
}

}  // namespace

Status Experience::Validate(const Schema& schema, bool require_complete) const {
  BBLIB_RETURN_IF_ERROR(ValidateId(experience_id, "experience_id", "/experience_id", true));
  BBLIB_RETURN_IF_ERROR(ValidateId(configuration, "configuration", "/configuration", true));
  BBLIB_RETURN_IF_ERROR(ValidateId(source, "source", "/source", false));
  BBLIB_RETURN_IF_ERROR(ValidateSetup(setup, "/setup"));
  if (state.size() != schema.state.size() || performance.size() != schema.performance.size()) {
    return Internal("experience vectors do not match the schema");
  }
  // Field names are built only on the error path: this runs once per recorded experience.
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (std::isnan(state[i])) {
      if (require_complete) {
        return Unprocessable("missing state feature", "/state/" + schema.state[i].name);
      }
    } else if (!std::isfinite(state[i])) {
      return InvalidArgument("state values must be finite numbers",
                             "/state/" + schema.state[i].name);
    }
  }
  for (std::size_t i = 0; i < performance.size(); ++i) {
    const auto& value = performance[i];
    auto field = [&](const char* suffix) {
      return "/performance/" + schema.performance[i].name + suffix;
    };
    if (std::isnan(value.mean)) {
      if (require_complete) return Unprocessable("missing performance feature", field(""));
    } else if (!std::isfinite(value.mean)) {
      return InvalidArgument("performance values must be finite numbers", field("/mean"));
    }
    if (!std::isnan(value.std) && (!std::isfinite(value.std) || value.std < 0)) {
      return InvalidArgument("a std must be a finite number >= 0", field("/std"));
    }
    if (!std::isnan(value.std) && std::isnan(value.mean)) {
      return Unprocessable("a std without a mean", field("/std"));
    }
  }
  return Status::Ok();
}

std::string Experience::ContentDigest(const Schema& schema,
                                      const std::string& configuration_hash) const {
  // Appended in place (JsonQuote and FormatNumber would each make a temporary string): the
  // bytes are those ExperienceTest.ContentDigestIsPinned pins.
  std::string text;
  text.reserve(160 + configuration_hash.size() + setup.size() + source.size() +
               40 * (state.size() + performance.size()));
  text += "{\"configuration\":";
  AppendJsonQuote(text, configuration_hash);
  text += ",\"outcome\":";
  AppendJsonQuote(text, OutcomeName(outcome));
  text += ",\"performance\":{";
  bool first = true;
  for (std::size_t i = 0; i < performance.size(); ++i) {
    if (std::isnan(performance[i].mean)) continue;
    if (!first) text.push_back(',');
    first = false;
    AppendJsonQuote(text, schema.performance[i].name);
    text += ":[";
    AppendNumber(text, performance[i].mean);
    text.push_back(',');
    if (std::isnan(performance[i].std)) {
      text += "null";
    } else {
      AppendNumber(text, performance[i].std);
    }
    text.push_back(']');
  }
  text += "},\"setup\":";
  AppendJsonQuote(text, setup);
  text += ",\"source\":";
  AppendJsonQuote(text, source);
  text += ",\"state\":{";
  first = true;
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (std::isnan(state[i])) continue;
    if (!first) text.push_back(',');
    first = false;
    AppendJsonQuote(text, schema.state[i].name);
    text.push_back(':');
    AppendNumber(text, state[i]);
  }
  text += "}}";
  return Sha256Hex(text);
}

EvaluationStats Experience::ToStats() const {
  EvaluationStats stats;
  stats.n = 1;
  stats.failures = outcome == Outcome::kFailure ? 1 : 0;
  stats.features.resize(performance.size());
  for (std::size_t i = 0; i < performance.size(); ++i) {
    if (std::isnan(performance[i].mean)) continue;
    stats.features[i].Add(performance[i].mean);
    if (!std::isnan(performance[i].std)) stats.features[i].AddCycleStd(performance[i].std);
  }
  return stats;
}

Status Aggregate::Validate(const Schema& schema) const {
  if (digest.size() != 64) return Internal("an aggregate needs a 64-hex-digit digest");
  BBLIB_RETURN_IF_ERROR(ValidateId(configuration, "configuration", "/configuration", true));
  BBLIB_RETURN_IF_ERROR(ValidateSetup(setup, "/setup"));
  if (stats.n <= 0) return Unprocessable("an evaluation needs a count > 0", "/evaluations");
  if (stats.failures < 0 || stats.failures > stats.n) {
    return Unprocessable("failures must lie in [0, n]", "/failures");
  }
  if (context.bins.size() > schema.state.size() ||
      stats.features.size() > schema.performance.size()) {
    return Internal("aggregate vectors do not match the schema");
  }
  for (std::size_t i = 0; i < stats.features.size(); ++i) {
    const auto& f = stats.features[i];
    std::string field = "/performance/" + schema.performance[i].name;
    if (f.count < 0 || f.count > stats.n || f.cycle_count < 0 || f.cycle_count > f.count) {
      return Unprocessable("feature counts must lie in [0, n]", field);
    }
    if (!std::isfinite(f.mean) || !std::isfinite(f.m2) || f.m2 < 0 ||
        !std::isfinite(f.cycle_mean) || f.cycle_mean < 0) {
      return InvalidArgument("statistics must be finite (and spreads >= 0)", field);
    }
  }
  return Status::Ok();
}

}  // namespace bblib
