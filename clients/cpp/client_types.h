// The plain values of the C++ client (clients/cpp/client.h): its options and what its calls
// return. Core types (Schema, Behavior, ConfigurationSpec, EvaluationRecord, Counts, Answer)
// are used as they are; these structs add the HTTP API's reports (SPEC section 5). Every field
// has a default. Plain values, thread-compatible.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "core/behavior.h"
#include "core/configuration.h"
#include "core/counts.h"
#include "core/evaluation.h"
#include "core/status.h"

namespace bblib::client {

struct ClientOptions {
  // "http://host:port" (or https://), optionally with a path prefix ("http://h:80/bblib").
  std::string url = "http://127.0.0.1:8080";
  std::string token;       // bearer token sent with writes (and with reads when read_token is empty)
  std::string read_token;  // bearer token sent with reads
  std::chrono::milliseconds timeout{10000};  // connect, read and write timeout of one attempt
  // Retryable calls (experience writes, reads) make at most 1 + retries attempts, after
  // connection failures and 503 answers; the k-th retry waits min(backoff * 2^k, max_backoff).
  int retries = 4;
  std::chrono::milliseconds backoff{100};
  std::chrono::milliseconds max_backoff{2000};
};

// One case base of the library with its sizes.
struct CaseBaseInfo {
  std::string name;
  Counts counts;
};

// GET /v1/health.
struct Health {
  std::string uuid;  // the library's UUID
  int schema_version = 0;
  std::vector<CaseBaseInfo> casebases;  // in name order
};

// POST .../behaviors and .../configurations.
struct PutResult {
  std::string name;
  std::string hash;      // content address
  bool created = false;  // false: the library already had this content under this name
};

// A configuration sent inline with the experiences that name it, with the behaviors it uses
// (those the library lacks are stored with the batch).
struct ConfigurationDefinition {
  ConfigurationSpec configuration;
  std::vector<Behavior> behaviors;
};

// POST .../experiences: new experiences stored, repeats (same experience_id and content)
// recognized, and each touched evaluation once, after the write.
struct RecordResult {
  std::int64_t stored = 0;
  std::int64_t duplicates = 0;
  std::vector<EvaluationRecord> evaluations;
};

// GET .../evaluations: a filter and a page.
struct EvaluationFilter {
  std::string setup;          // empty: all; "sim" also admits "sim:*"
  std::string configuration;  // empty: all
  std::int64_t offset = 0;
  std::int64_t limit = 1000;  // the server allows 0..10000
};

struct EvaluationPage {
  std::vector<EvaluationRecord> evaluations;
  std::int64_t offset = 0;
  std::int64_t limit = 0;
  std::int64_t next_offset = -1;  // -1: no further page
};

// DELETE .../experiences?source=.
struct ForgetResult {
  std::int64_t experiences_removed = 0;
  std::int64_t aggregates_removed = 0;
  std::int64_t evaluations_recomputed = 0;
  std::int64_t evaluations_removed = 0;
  std::vector<EvaluationRecord> evaluations;  // the recomputed ones
};

// POST .../import.
struct ImportResult {
  std::int64_t behaviors_added = 0;
  std::int64_t configurations_added = 0;
  std::int64_t contexts_added = 0;
  std::int64_t evaluations_added = 0;
  std::int64_t experiences_added = 0;
  std::int64_t aggregates_added = 0;
  std::int64_t duplicates = 0;
  std::vector<std::string> renames;
  std::vector<EvaluationRecord> evaluations;
};

enum class ExportFormat { kJson, kYaml };

// True for a refusal by the server's token check or access policy (HTTP 401 or 403; such a
// Status has code kFailedPrecondition and details "http_status" and "error").
bool IsAuthError(const Status& status);

}  // namespace bblib::client
