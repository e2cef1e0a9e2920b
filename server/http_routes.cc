#include "server/http_routes.h"

#include <charconv>

#include "core/canonical.h"
#include "protocol/feature_json.h"
#include "protocol/json_codec.h"
#include "protocol/library_document.h"
#include "protocol/query_json.h"
#include "server/dashboard_routes.h"
#include "server/metrics.h"
#include "server/service.h"

namespace bblib {
namespace {

RouteReply Json(std::string body, int http_status = 200) {
  RouteReply reply;
  reply.http_status = http_status;
  reply.body = std::move(body);
  return reply;
}

RouteReply Error(Status status) {
  RouteReply reply;
  reply.status = std::move(status);
  return reply;
}

// A non-negative integer query parameter, or `fallback` when absent.
Result<std::int64_t> IntParam(const ParamGetter& param, const std::string& key,
                              std::int64_t fallback, std::int64_t max, std::int64_t min = 0) {
  auto text = param(key);
  if (!text) return fallback;
  std::int64_t value = -1;
  auto [ptr, error] = std::from_chars(text->data(), text->data() + text->size(), value);
  if (error != std::errc() || ptr != text->data() + text->size() || value < min || value > max) {
    return InvalidArgument("query parameter " + key + " must be an integer in [" +
                               std::to_string(min) + ", " + std::to_string(max) + "]",
                           key);
  }
  return value;
}

// A refusal of one element of a batch as a JSON Pointer into the request, as the decoder's
// are: the store names the field within the experience ("/experience_id") and its index; the
// answer says "/experiences/3/experience_id". A single experience's field stays as it is.
Status InBatch(Status status, bool batch) {
  const auto& details = status.details();
  auto index = details.find("index");
  auto field = details.find("field");
  if (!batch || index == details.end()) return status;
  if (field != details.end() && field->second.rfind("/experiences/", 0) == 0) return status;
  std::map<std::string, std::string> named = details;
  named["field"] = "/experiences/" + index->second + (field == details.end() ? "" : field->second);
  return Status(status.code(), status.message(), std::move(named));
}

RouteReply HealthRoute(Service& service) {
  auto health = service.GetHealth();
  if (!health.ok() && health.status().code() == StatusCode::kUnavailable) {
    // The counts come from the database: while it cannot answer, say so (503, Retry-After).
    return Error(Status(StatusCode::kUnavailable,
                        "the library's database is unavailable: " + health.status().message(),
                        health.status().details())
                     .With("database", "unavailable"));
  }
  if (!health.ok()) return Error(health.status());
  std::vector<std::pair<std::string, std::string>> casebases;
  for (const auto& [name, counts] : health->casebases) {
    casebases.emplace_back(name, EncodeCountsJson(counts));
  }
  return Json(ComposeJsonObject({{"status", "\"ok\""},
                                 {"database", "\"ok\""},
                                 {"library", JsonQuote(health->uuid)},
                                 {"schema_version", std::to_string(health->schema_version)},
                                 {"casebases", ComposeJsonObject(casebases)}}));
}

RouteReply CaseBases(Service& service, const std::string& method, const std::string& body) {
  if (method == "POST") {
    auto schema = DecodeSchemaJson(body);
    if (!schema.ok()) return Error(schema.status());
    Status created = service.CreateCaseBase(*schema);
    if (!created.ok()) return Error(created);
    return Json(EncodeSchemaJson(*schema), 201);
  }
  auto schemas = service.ListCaseBases();
  if (!schemas.ok()) return Error(schemas.status());
  std::vector<std::string> items;
  for (const auto& schema : *schemas) {
    auto counts = service.Count(schema.name);
    if (!counts.ok()) return Error(counts.status());
    items.push_back(ComposeJsonObject(
        {{"name", JsonQuote(schema.name)}, {"counts", EncodeCountsJson(*counts)}}));
  }
  return Json(ComposeJsonObject({{"casebases", ComposeJsonArray(items)}}));
}

RouteReply CaseBase(Service& service, const std::string& casebase) {
  auto schema = service.SchemaOf(casebase);
  if (!schema.ok()) return Error(schema.status());
  auto counts = service.Count(casebase);
  if (!counts.ok()) return Error(counts.status());
  return Json(ComposeJsonObject(
      {{"schema", EncodeSchemaJson(**schema)}, {"counts", EncodeCountsJson(*counts)}}));
}

RouteReply Features(Service& service, const std::string& casebase, const std::string& body) {
  if (!service.SchemaOf(casebase).ok()) return Error(NotFound("no case base '" + casebase + "'"));
  auto addition = DecodeFeatureAdditionJson(body);
  if (!addition.ok()) return Error(addition.status());
  Status added = addition->state
                     ? service.AddStateFeature(casebase, addition->state_feature)
                     : service.AddPerformanceFeature(casebase, addition->performance_feature);
  if (!added.ok()) return Error(added);
  auto schema = service.SchemaOf(casebase);
  if (!schema.ok()) return Error(schema.status());
  return Json(EncodeSchemaJson(**schema), 201);
}

RouteReply PutReply(const PutReport& report) {
  return Json(ComposeJsonObject({{"name", JsonQuote(report.name)},
                                 {"hash", JsonQuote(report.hash)},
                                 {"created", report.created ? "true" : "false"}}),
              report.created ? 201 : 200);
}

RouteReply Behaviors(Service& service, const RouteMatch& m, const std::string& method,
                     const std::string& body) {
  const std::string& casebase = m.params[0];
  if (!service.SchemaOf(casebase).ok()) return Error(NotFound("no case base '" + casebase + "'"));
  if (method == "POST") {
    auto behavior = DecodeBehaviorJson(body);
    if (!behavior.ok()) return Error(behavior.status());
    auto report = service.PutBehavior(casebase, *behavior);
    if (!report.ok()) return Error(report.status());
    return PutReply(*report);
  }
  if (m.route == RouteId::kBehavior) {
    auto behavior = service.GetBehavior(casebase, m.params[1]);
    if (!behavior.ok()) return Error(behavior.status());
    return Json(EncodeBehaviorJson(*behavior));
  }
  auto behaviors = service.ListBehaviors(casebase);
  if (!behaviors.ok()) return Error(behaviors.status());
  return Json(ComposeJsonObject({{"behaviors", EncodeBehaviorsJson(*behaviors)}}));
}

RouteReply Configurations(Service& service, const RouteMatch& m, const std::string& method,
                          const std::string& body) {
  const std::string& casebase = m.params[0];
  if (!service.SchemaOf(casebase).ok()) return Error(NotFound("no case base '" + casebase + "'"));
  if (method == "POST") {
    auto spec = DecodeConfigurationJson(body);
    if (!spec.ok()) return Error(spec.status());
    auto report = service.PutConfiguration(casebase, *spec);
    if (!report.ok()) return Error(report.status());
    return PutReply(*report);
  }
  if (m.route == RouteId::kConfiguration) {
    auto spec = service.GetConfiguration(casebase, m.params[1]);
    if (!spec.ok()) return Error(spec.status());
    return Json(EncodeConfigurationJson(*spec));
  }
  auto specs = service.ListConfigurations(casebase);
  if (!specs.ok()) return Error(specs.status());
  return Json(ComposeJsonObject({{"configurations", EncodeConfigurationsJson(*specs)}}));
}

RouteReply Experiences(Service& service, const RouteMatch& m, const std::string& method,
                       const std::string& body, const ParamGetter& param,
                       const ReplyLater* later) {
  const std::string& casebase = m.params[0];
  auto schema = service.SchemaOf(casebase);
  if (!schema.ok()) return Error(schema.status());
  if (method == "DELETE") {
    auto source = param("source");
    if (!source || source->empty()) {
      return Error(InvalidArgument("DELETE .../experiences needs ?source=NAME", "source"));
    }
    auto report = service.Forget(casebase, *source);
    if (!report.ok()) return Error(report.status());
    return Json(EncodeForgetReport(*report, **schema));
  }
  auto batch = DecodeExperiencesJson(body, **schema);
  if (!batch.ok()) return Error(batch.status());
  std::vector<ExperienceWrite> writes;
  writes.reserve(batch->items.size());
  for (auto& item : batch->items) {
    ExperienceWrite write;
    write.experience = std::move(item.experience);
    if (item.inline_configuration) {
      write.has_inline = true;
      write.configuration = std::move(item.inline_configuration->configuration);
      write.definitions = std::move(item.inline_configuration->definitions);
    }
    writes.push_back(std::move(write));
  }
  // The answer to a recorded batch, or its refusal.
  auto reply = [is_batch = batch->batch](const Result<RecordReport>& report,
                                         const Schema& of) {
    if (!report.ok()) return Error(InBatch(report.status(), is_batch));
    return Json(EncodeRecordReport(*report, of), report->stored > 0 ? 201 : 200);
  };
  if (later == nullptr) {
    return reply(service.RecordExperiences(casebase, std::move(writes)), **schema);
  }
  Status queued = service.RecordExperiencesAsync(
      casebase, std::move(writes),
      [reply, later = *later, of = *schema](Result<RecordReport> report) {
        later(reply(report, *of));
      });
  if (!queued.ok()) return Error(InBatch(std::move(queued), batch->batch));
  RouteReply deferred;
  deferred.deferred = true;
  return deferred;
}

RouteReply Evaluations(Service& service, const std::string& casebase, const ParamGetter& param) {
  auto schema = service.SchemaOf(casebase);
  if (!schema.ok()) return Error(schema.status());
  EvaluationFilter filter;
  filter.setup = param("setup").value_or("");
  filter.configuration = param("configuration").value_or("");
  auto offset = IntParam(param, "offset", 0, std::int64_t{1} << 40);
  if (!offset.ok()) return Error(offset.status());
  // At least 1: a page of none would name its own offset as the next one (a client that follows
  // next_offset would loop).
  auto limit = IntParam(param, "limit", 1000, 10000, 1);
  if (!limit.ok()) return Error(limit.status());
  filter.offset = *offset;
  filter.limit = *limit;
  auto records = service.ListEvaluations(casebase, filter);
  if (!records.ok()) return Error(records.status());
  std::vector<std::pair<std::string, std::string>> members = {
      {"evaluations", EncodeEvaluationsJson(*records, **schema)},
      {"offset", std::to_string(*offset)},
      {"limit", std::to_string(*limit)}};
  if (static_cast<std::int64_t>(records->size()) == *limit) {
    members.emplace_back("next_offset", std::to_string(*offset + *limit));
  }
  return Json(ComposeJsonObject(members));
}

RouteReply Import(Service& service, const std::string& casebase, const std::string& body) {
  auto content = DecodeLibraryDocument(body, "request body");
  if (!content.ok()) return Error(content.status());
  for (const auto& cb : content->casebases) {
    if (cb.schema.name != casebase) {
      return Error(Unprocessable("the document holds case base '" + cb.schema.name +
                                     "', but the route names '" + casebase + "'",
                                 "/casebases"));
    }
  }
  auto report = service.Import(*content);
  if (!report.ok()) return Error(report.status());
  auto schema = service.SchemaOf(casebase);
  if (!schema.ok()) return Error(schema.status());
  return Json(EncodeApplyReport(*report, **schema));
}

RouteReply Export(Service& service, const std::string& casebase, const ParamGetter& param) {
  std::string format = param("format").value_or("json");
  if (format != "json" && format != "yaml") {
    return Error(InvalidArgument("format must be json or yaml", "format"));
  }
  if (!service.SchemaOf(casebase).ok()) return Error(NotFound("no case base '" + casebase + "'"));
  auto content = service.Export(casebase);
  if (!content.ok()) return Error(content.status());
  RouteReply reply = Json(EncodeLibraryDocument(
      *content, format == "json" ? DocumentFormat::kJson : DocumentFormat::kYaml));
  if (format == "yaml") reply.content_type = "application/yaml";
  return reply;
}

RouteReply QueryRoute(Service& service, const std::string& casebase, const std::string& body) {
  // The cached schema, shared (no copy per query).
  auto schema = service.SchemaOf(casebase);
  if (!schema.ok()) return Error(schema.status());
  auto request = DecodeQuery(body, **schema);
  if (!request.ok()) return Error(request.status());
  auto answer = service.Query(casebase, *request);
  if (!answer.ok()) return Error(answer.status());
  return Json(EncodeAnswer(*answer, **schema));
}

}  // namespace

RouteReply HandleRoute(Service& service, Metrics& metrics, const RouteMatch& m,
                       const std::string& method, const std::string& body,
                       const ParamGetter& param, const std::string& content_type,
                       const ReplyLater* later) {
  (void)content_type;
  switch (m.route) {
    case RouteId::kHealth: return HealthRoute(service);
    case RouteId::kMetrics: {
      RouteReply reply;
      reply.body = metrics.Render();
      // The counts of /v1/health (cached until a commit); none while the database is down.
      auto health = service.GetHealth();
      reply.body += Metrics::RenderLibrary(health.ok() ? &health->casebases : nullptr);
      reply.content_type = "text/plain; version=0.0.4";
      return reply;
    }
    case RouteId::kCaseBases: return CaseBases(service, method, body);
    case RouteId::kCaseBase: return CaseBase(service, m.params[0]);
    case RouteId::kFeatures: return Features(service, m.params[0], body);
    case RouteId::kBehaviors:
    case RouteId::kBehavior: return Behaviors(service, m, method, body);
    case RouteId::kConfigurations:
    case RouteId::kConfiguration: return Configurations(service, m, method, body);
    case RouteId::kExperiences: return Experiences(service, m, method, body, param, later);
    case RouteId::kQuery: return QueryRoute(service, m.params[0], body);
    case RouteId::kEvaluations: return Evaluations(service, m.params[0], param);
    case RouteId::kStats: return StatsRoute(service, m.params[0], param);
    case RouteId::kPlot: return PlotRoute(service, m.params[0], m.params[1], param);
    case RouteId::kDashboard:
    case RouteId::kDashboardScript:
    case RouteId::kDashboardStyle: return DashboardAssetRoute(m.route);
    case RouteId::kImport: return Import(service, m.params[0], body);
    case RouteId::kExport: return Export(service, m.params[0], param);
  }
  return Error(Internal("unrouted"));
}

}  // namespace bblib
