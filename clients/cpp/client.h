// Client: a typed C++ client of bblib's HTTP/JSON API (SPEC section 5, docs/openapi.yaml) for
// the `bblib` CLI's --server options, the simulation runner and robots. Every call returns a
// Status or Result: the server's error body becomes a Status with the matching code, message
// and details (field, index); a connection failure is kUnavailable naming the URL (see
// http_transport.h for the table, client_types.h for the options).
//
//   auto client = bblib::client::Client::Create({.url = "http://127.0.0.1:8080"});
//   if (!client.ok()) return client.status();
//   auto schema = (*client)->GetCaseBase("hexapod");
//   auto result = (*client)->RecordExperiences("hexapod", *schema, experiences);
//
// Retries: experience writes (the server deduplicates by experience_id) and reads (GET, and the
// query) are resent with the same body after a connection failure or a 503, at most
// options.retries times with bounded exponential backoff; every other write is sent once (a
// failed one may or may not have been applied: read back to know).
//
// Ownership and threads: a Client owns one keep-alive connection (a cpp-httplib client with
// TCP_NODELAY). It is not thread-safe: use one Client per thread (they are cheap).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "clients/cpp/client_types.h"
#include "core/behavior.h"
#include "core/configuration.h"
#include "core/experience.h"
#include "core/query_request.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib::client {

class HttpTransport;

class Client {
 public:
  // Checks the options (URL, retries, timeouts; kInvalidArgument with details "field") and
  // prepares the connection; nothing is sent until the first call.
  static Result<std::unique_ptr<Client>> Create(const ClientOptions& options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // The base URL, as errors name it.
  std::string url() const;

  // GET /v1/health: the library's UUID, schema version and counts per case base.
  Result<Health> GetHealth();

  // Case bases: list with counts, one schema, create (kConflict when the name is taken).
  Result<std::vector<CaseBaseInfo>> ListCaseBases();
  Result<Schema> GetCaseBase(const std::string& casebase);
  Status CreateCaseBase(const Schema& schema);

  // Behaviors and configurations (kConflict for a known name with other content).
  Result<PutResult> PutBehavior(const std::string& casebase, const Behavior& behavior);
  Result<Behavior> GetBehavior(const std::string& casebase, const std::string& name);
  Result<std::vector<Behavior>> ListBehaviors(const std::string& casebase);
  Result<PutResult> PutConfiguration(const std::string& casebase,
                                     const ConfigurationSpec& configuration);
  Result<ConfigurationSpec> GetConfiguration(const std::string& casebase,
                                             const std::string& name);
  Result<std::vector<ConfigurationSpec>> ListConfigurations(const std::string& casebase);

  // POST .../experiences, all or nothing. `schema` is the case base's (for encoding and for
  // reading the touched evaluations back). The first experience naming a configuration of
  // `inline_configurations` carries it inline. An empty batch sends nothing; more than
  // kMaxExperienceBatch (protocol/json_codec.h, 10000) is kTooLarge without sending.
  Result<RecordResult> RecordExperiences(
      const std::string& casebase, const Schema& schema, const std::vector<Experience>& experiences,
      const std::vector<ConfigurationDefinition>& inline_configurations = {});
  // The same with a body already encoded (one experience or {"experiences": [...]}), as the
  // simulation runner writes them; retried like RecordExperiences.
  Result<RecordResult> RecordExperiencesJson(const std::string& casebase, const Schema& schema,
                                             const std::string& body);

  // POST .../query: the chosen configuration, predictions, candidates and explanation.
  Result<Answer> Query(const std::string& casebase, const Schema& schema,
                       const QueryRequest& request);

  // GET .../evaluations: one page; follow next_offset for the next.
  Result<EvaluationPage> ListEvaluations(const std::string& casebase, const Schema& schema,
                                         const EvaluationFilter& filter = {});

  // GET .../stats (the maturity report), as the server's JSON text; `setup` filters.
  Result<std::string> Stats(const std::string& casebase, const std::string& setup = "");

  // DELETE .../experiences?source=: removes one source's contributions (not retried).
  Result<ForgetResult> Forget(const std::string& casebase, const Schema& schema,
                              const std::string& source);

  // GET .../export: the library document of one case base (docs/library_format.md).
  Result<std::string> Export(const std::string& casebase, ExportFormat format = ExportFormat::kJson);
  // POST .../import of a library document (JSON or YAML) holding only `casebase` (which it may
  // create); the touched evaluations are read with the case base's schema after the import.
  Result<ImportResult> Import(const std::string& casebase, const std::string& document);

 private:
  explicit Client(std::unique_ptr<HttpTransport> transport);
  std::string CaseBasePath(const std::string& casebase) const;

  std::unique_ptr<HttpTransport> transport_;
};

}  // namespace bblib::client
