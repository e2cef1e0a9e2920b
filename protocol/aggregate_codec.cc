// Imported aggregates (the library document's "aggregates" entries) as JSON trees.
#include <limits>
#include <string>

#include "protocol/codec_tree.h"

namespace bblib::protocol {

Json EncodeAggregate(const Aggregate& a, const Schema& schema) {
  Json out = Json::object();
  out["digest"] = a.digest;
  out["configuration"] = a.configuration;
  out["setup"] = a.setup;
  out["source"] = a.source;
  out["committed_at_ms"] = a.committed_at_ms;
  out["context"] = EncodeContext(a.context, schema);
  out["n"] = a.stats.n;
  out["failures"] = a.stats.failures;
  Json performance = Json::object();
  for (std::size_t i = 0; i < a.stats.features.size() && i < schema.performance.size(); ++i) {
    const FeatureStats& f = a.stats.features[i];
    if (f == FeatureStats{}) continue;
    performance[schema.performance[i].name] = {{"count", f.count},
                                               {"mean", f.mean},
                                               {"m2", f.m2},
                                               {"cycle_count", f.cycle_count},
                                               {"cycle_mean", f.cycle_mean}};
  }
  out["performance"] = std::move(performance);
  return out;
}

Result<Aggregate> DecodeAggregate(const Json& body, const std::string& base, const Schema& schema,
                                  const ReadOptions& options) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  BBLIB_RETURN_IF_ERROR(CheckKeys(body, base,
                                  {"digest", "configuration", "setup", "source", "committed_at_ms",
                                   "context", "n", "failures", "performance"}));
  Aggregate a;
  BBLIB_ASSIGN_OR_RETURN(a.digest, GetString(body, "digest", base));
  if (a.digest.size() != 64 ||
      a.digest.find_first_not_of("0123456789abcdef") != std::string::npos) {
    return Unprocessable("a digest is 64 lower-case hex digits", Pointer(base, "digest"));
  }
  BBLIB_ASSIGN_OR_RETURN(a.configuration, GetString(body, "configuration", base, options));
  BBLIB_ASSIGN_OR_RETURN(a.setup, GetString(body, "setup", base, options));
  BBLIB_RETURN_IF_ERROR(GetOptionalString(body, "source", base, &a.source, options));
  BBLIB_RETURN_IF_ERROR(GetOptionalInteger(body, "committed_at_ms", base, 0,
                                           std::numeric_limits<std::int64_t>::max(),
                                           &a.committed_at_ms));
  constexpr std::int64_t kMaxCount = std::int64_t{1} << 53;
  BBLIB_ASSIGN_OR_RETURN(const Json* n, Member(body, "n", base));
  BBLIB_ASSIGN_OR_RETURN(a.stats.n, AsInteger(*n, Pointer(base, "n"), 1, kMaxCount));
  BBLIB_RETURN_IF_ERROR(
      GetOptionalInteger(body, "failures", base, 0, a.stats.n, &a.stats.failures));
  // Context: feature -> value (bin centers when written by bblib), discretized by the schema.
  BBLIB_ASSIGN_OR_RETURN(const Json* context, Member(body, "context", base));
  std::string context_field = Pointer(base, "context");
  BBLIB_RETURN_IF_ERROR(ExpectObject(*context, context_field));
  std::vector<double> values(schema.state.size(), kAbsent);
  for (auto it = context->begin(); it != context->end(); ++it) {
    std::string at = Pointer(context_field, it.key());
    int index = schema.FindState(it.key());
    if (index < 0) return Unprocessable("unknown state feature '" + it.key() + "'", at);
    BBLIB_ASSIGN_OR_RETURN(values[static_cast<std::size_t>(index)], AsNumber(*it, at));
  }
  a.context = Context::Discretize(schema, values);
  a.stats.features.assign(schema.performance.size(), FeatureStats{});
  BBLIB_ASSIGN_OR_RETURN(const Json* performance, Member(body, "performance", base));
  std::string perf_field = Pointer(base, "performance");
  BBLIB_RETURN_IF_ERROR(ExpectObject(*performance, perf_field));
  for (auto it = performance->begin(); it != performance->end(); ++it) {
    std::string at = Pointer(perf_field, it.key());
    int index = schema.FindPerformance(it.key());
    if (index < 0) return Unprocessable("unknown performance feature '" + it.key() + "'", at);
    BBLIB_RETURN_IF_ERROR(ExpectObject(*it, at));
    BBLIB_RETURN_IF_ERROR(CheckKeys(*it, at, {"count", "mean", "m2", "cycle_count", "cycle_mean"}));
    FeatureStats& f = a.stats.features[static_cast<std::size_t>(index)];
    BBLIB_ASSIGN_OR_RETURN(const Json* count, Member(*it, "count", at));
    BBLIB_ASSIGN_OR_RETURN(f.count, AsInteger(*count, Pointer(at, "count"), 0, a.stats.n));
    BBLIB_ASSIGN_OR_RETURN(f.mean, GetNumber(*it, "mean", at));
    BBLIB_ASSIGN_OR_RETURN(f.m2, GetNumber(*it, "m2", at));
    BBLIB_RETURN_IF_ERROR(GetOptionalInteger(*it, "cycle_count", at, 0, f.count, &f.cycle_count));
    BBLIB_RETURN_IF_ERROR(GetOptionalNumber(*it, "cycle_mean", at, &f.cycle_mean));
  }
  Status valid = a.Validate(schema);
  if (!valid.ok()) {
    auto field = valid.details().find("field");
    return Status(valid.code(), valid.message(),
                  {{"field", base + (field == valid.details().end() ? "" : field->second)}});
  }
  return a;
}

}  // namespace bblib::protocol
