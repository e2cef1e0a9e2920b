#include "clients/cpp/client.h"

#include "clients/cpp/http_transport.h"
#include "protocol/client_json.h"
#include "protocol/json_codec.h"
#include "protocol/query_json.h"

namespace bblib::client {
namespace {

// A 2xx body that does not decode is the server's fault (or a stranger's): kInternal, keeping
// the decoder's field.
template <typename T>
Result<T> Answered(Result<T> decoded, const std::string& what) {
  if (decoded.ok()) return decoded;
  return Status(StatusCode::kInternal, "unexpected answer to " + what + ": " +
                                           decoded.status().message(),
                decoded.status().details());
}

HttpCall Get(std::string target, bool retry = true) {
  HttpCall call;
  call.target = std::move(target);
  call.retry = retry;
  return call;
}

HttpCall Post(std::string target, std::string body, Access access, bool retry) {
  HttpCall call;
  call.method = "POST";
  call.target = std::move(target);
  call.body = std::move(body);
  call.access = access;
  call.retry = retry;
  return call;
}

}  // namespace

Client::Client(std::unique_ptr<HttpTransport> transport) : transport_(std::move(transport)) {}
Client::~Client() = default;

Result<std::unique_ptr<Client>> Client::Create(const ClientOptions& options) {
  BBLIB_ASSIGN_OR_RETURN(std::unique_ptr<HttpTransport> transport, HttpTransport::Create(options));
  return std::unique_ptr<Client>(new Client(std::move(transport)));
}

std::string Client::url() const { return transport_->url().ToString(); }

std::string Client::CaseBasePath(const std::string& casebase) const {
  return "/v1/casebases/" + PercentEncode(casebase);
}

Result<Health> Client::GetHealth() {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(Get("/v1/health")));
  BBLIB_ASSIGN_OR_RETURN(HealthReply decoded, Answered(DecodeHealthJson(reply.body), "health"));
  Health health{decoded.uuid, decoded.schema_version, {}};
  for (auto& [name, counts] : decoded.casebases) health.casebases.push_back({name, counts});
  return health;
}

Result<std::vector<CaseBaseInfo>> Client::ListCaseBases() {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(Get("/v1/casebases")));
  BBLIB_ASSIGN_OR_RETURN(auto decoded,
                         Answered(DecodeCaseBaseListJson(reply.body), "the case base list"));
  std::vector<CaseBaseInfo> out;
  for (auto& [name, counts] : decoded) out.push_back({name, counts});
  return out;
}

Result<Schema> Client::GetCaseBase(const std::string& casebase) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(Get(CaseBasePath(casebase))));
  BBLIB_ASSIGN_OR_RETURN(CaseBaseReply decoded,
                         Answered(DecodeCaseBaseJson(reply.body), "case base " + casebase));
  return std::move(decoded.schema);
}

Status Client::CreateCaseBase(const Schema& schema) {
  return transport_
      ->Send(Post("/v1/casebases", EncodeSchemaJson(schema), Access::kWrite, false))
      .status();
}

Result<PutResult> Client::PutBehavior(const std::string& casebase, const Behavior& behavior) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply,
                         transport_->Send(Post(CaseBasePath(casebase) + "/behaviors",
                                               EncodeBehaviorJson(behavior), Access::kWrite,
                                               false)));
  BBLIB_ASSIGN_OR_RETURN(PutReply put, Answered(DecodePutReplyJson(reply.body), "a behavior put"));
  return PutResult{put.name, put.hash, put.created};
}

Result<Behavior> Client::GetBehavior(const std::string& casebase, const std::string& name) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(Get(
                                              CaseBasePath(casebase) + "/behaviors/" +
                                              PercentEncode(name))));
  return Answered(DecodeBehaviorJson(reply.body), "behavior " + name);
}

Result<std::vector<Behavior>> Client::ListBehaviors(const std::string& casebase) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply,
                         transport_->Send(Get(CaseBasePath(casebase) + "/behaviors")));
  return Answered(DecodeBehaviorListJson(reply.body), "the behavior list");
}

Result<PutResult> Client::PutConfiguration(const std::string& casebase,
                                           const ConfigurationSpec& configuration) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply,
                         transport_->Send(Post(CaseBasePath(casebase) + "/configurations",
                                               EncodeConfigurationJson(configuration),
                                               Access::kWrite, false)));
  BBLIB_ASSIGN_OR_RETURN(PutReply put,
                         Answered(DecodePutReplyJson(reply.body), "a configuration put"));
  return PutResult{put.name, put.hash, put.created};
}

Result<ConfigurationSpec> Client::GetConfiguration(const std::string& casebase,
                                                   const std::string& name) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(Get(
                                              CaseBasePath(casebase) + "/configurations/" +
                                              PercentEncode(name))));
  return Answered(DecodeConfigurationJson(reply.body), "configuration " + name);
}

Result<std::vector<ConfigurationSpec>> Client::ListConfigurations(const std::string& casebase) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply,
                         transport_->Send(Get(CaseBasePath(casebase) + "/configurations")));
  return Answered(DecodeConfigurationListJson(reply.body), "the configuration list");
}

Result<RecordResult> Client::RecordExperiences(
    const std::string& casebase, const Schema& schema, const std::vector<Experience>& experiences,
    const std::vector<ConfigurationDefinition>& inline_configurations) {
  if (experiences.empty()) return RecordResult{};
  if (experiences.size() > kMaxExperienceBatch) {
    return Status(StatusCode::kTooLarge,
                  std::to_string(experiences.size()) + " experiences in one batch (at most " +
                      std::to_string(kMaxExperienceBatch) + ")",
                  {{"field", "/experiences"}});
  }
  std::vector<InlineConfiguration> inlines;
  for (const auto& definition : inline_configurations) {
    inlines.push_back({definition.configuration, definition.behaviors});
  }
  return RecordExperiencesJson(casebase, schema,
                               EncodeExperienceBatchWithInlineJson(experiences, schema, inlines));
}

Result<RecordResult> Client::RecordExperiencesJson(const std::string& casebase,
                                                   const Schema& schema, const std::string& body) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply,
                         transport_->Send(Post(CaseBasePath(casebase) + "/experiences", body,
                                               Access::kWrite, /*retry=*/true)));
  BBLIB_ASSIGN_OR_RETURN(RecordReply decoded,
                         Answered(DecodeRecordReplyJson(reply.body, schema), "an experience post"));
  return RecordResult{decoded.stored, decoded.duplicates, std::move(decoded.evaluations)};
}

Result<Answer> Client::Query(const std::string& casebase, const Schema& schema,
                             const QueryRequest& request) {
  // A query reads: it is retried like a GET.
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply,
                         transport_->Send(Post(CaseBasePath(casebase) + "/query",
                                               EncodeQuery(request, schema), Access::kRead,
                                               /*retry=*/true)));
  return Answered(DecodeAnswer(reply.body, schema), "a query");
}

Result<EvaluationPage> Client::ListEvaluations(const std::string& casebase, const Schema& schema,
                                               const EvaluationFilter& filter) {
  std::string target = CaseBasePath(casebase) + "/evaluations?offset=" +
                       std::to_string(filter.offset) + "&limit=" + std::to_string(filter.limit);
  if (!filter.setup.empty()) target += "&setup=" + PercentEncode(filter.setup);
  if (!filter.configuration.empty()) {
    target += "&configuration=" + PercentEncode(filter.configuration);
  }
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(Get(target)));
  BBLIB_ASSIGN_OR_RETURN(EvaluationPageReply page,
                         Answered(DecodeEvaluationPageJson(reply.body, schema), "evaluations"));
  return EvaluationPage{std::move(page.evaluations), page.offset, page.limit,
                        page.next_offset};
}

Result<std::string> Client::Stats(const std::string& casebase, const std::string& setup) {
  std::string target = CaseBasePath(casebase) + "/stats";
  if (!setup.empty()) target += "?setup=" + PercentEncode(setup);
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(Get(target)));
  return std::move(reply.body);
}

Result<ForgetResult> Client::Forget(const std::string& casebase, const Schema& schema,
                                    const std::string& source) {
  HttpCall call;
  call.method = "DELETE";
  call.target = CaseBasePath(casebase) + "/experiences?source=" + PercentEncode(source);
  call.access = Access::kWrite;
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(call));
  BBLIB_ASSIGN_OR_RETURN(ForgetReply f,
                         Answered(DecodeForgetReplyJson(reply.body, schema), "a forget"));
  return ForgetResult{f.experiences_removed, f.aggregates_removed, f.evaluations_recomputed,
                      f.evaluations_removed, std::move(f.evaluations)};
}

Result<std::string> Client::Export(const std::string& casebase, ExportFormat format) {
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply,
                         transport_->Send(Get(CaseBasePath(casebase) + "/export?format=" +
                                              (format == ExportFormat::kJson ? "json" : "yaml"))));
  return std::move(reply.body);
}

Result<ImportResult> Client::Import(const std::string& casebase, const std::string& document) {
  HttpCall call = Post(CaseBasePath(casebase) + "/import", document, Access::kWrite, false);
  std::size_t first = document.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || document[first] != '{') call.content_type = "application/yaml";
  BBLIB_ASSIGN_OR_RETURN(HttpReply reply, transport_->Send(call));
  // The document may have created the case base: its schema decodes the evaluations.
  Result<Schema> schema = GetCaseBase(casebase);
  if (!schema.ok()) return schema.status().Prefixed("imported, but reading the schema failed");
  BBLIB_ASSIGN_OR_RETURN(ApplyReply a, Answered(DecodeApplyReplyJson(reply.body, *schema),
                                                "an import"));
  const ApplyReportFields& f = a.fields;
  return ImportResult{f.behaviors_added,   f.configurations_added, f.contexts_added,
                      f.evaluations_added, f.experiences_added,    f.aggregates_added,
                      f.duplicates,        f.renames,              std::move(a.evaluations)};
}

}  // namespace bblib::client
