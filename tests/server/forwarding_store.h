// ForwardingStore: a Store that holds a real store (SQLite in the tests) and forwards every call
// to it, except WriteBatchFrom, which it leaves at Store's default: collect every operation
// handed over, then call WriteBatch. SqliteStore overrides WriteBatchFrom (it runs each
// operation at once) and is final, so without this class only PostgreSQL exercises the
// collecting default; with it a SQLite test can drive the WriteQueue through it (the bug of
// abf5ba6, fixed in 0293254: one wrapper around "the current operation" made the collected
// batch run its last operation N times).
//
// Owns the inner store. Thread-compatible, like the store it holds. Failures are the inner
// store's, unchanged.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "storage/store.h"

namespace bblib::testing {

class ForwardingStore : public Store {
 public:
  explicit ForwardingStore(std::unique_ptr<Store> inner) : inner_(std::move(inner)) {}

  // Calls of the default WriteBatchFrom (each one's collected batch size), for the tests.
  const std::vector<std::size_t>& collected_batches() const { return collected_; }

  const std::string& uuid() const override { return inner_->uuid(); }
  int schema_version() const override { return inner_->schema_version(); }
  const std::string& location() const override { return inner_->location(); }
  Result<std::vector<Schema>> ListCaseBases() override { return inner_->ListCaseBases(); }
  Result<Schema> GetCaseBase(const std::string& casebase) override;
  Status CreateCaseBase(const Schema& schema) override;
  Status AddStateFeature(const std::string& casebase, const StateFeature& feature) override;
  Status AddPerformanceFeature(const std::string& casebase,
                               const PerformanceFeature& feature) override;
  Result<PutReport> PutBehavior(const std::string& casebase, const Behavior& behavior,
                                NamePolicy policy) override;
  Result<Behavior> GetBehavior(const std::string& casebase, const std::string& name) override;
  Result<std::vector<Behavior>> ListBehaviors(const std::string& casebase) override;
  Result<PutReport> PutConfiguration(const std::string& casebase,
                                     const ConfigurationSpec& configuration,
                                     NamePolicy policy) override;
  Result<ConfigurationSpec> GetConfiguration(const std::string& casebase,
                                             const std::string& name) override;
  Result<std::vector<ConfigurationSpec>> ListConfigurations(const std::string& casebase) override;
  Result<RecordReport> RecordExperiences(const std::string& casebase,
                                         const std::vector<Experience>& experiences) override;
  Result<ApplyReport> Apply(const LibraryContent& content) override;
  Result<LibraryContent> Read(const std::string& casebase) override;
  Result<ForgetReport> Forget(const std::string& casebase, const std::string& source) override;
  Result<std::vector<EvaluationRecord>> ListEvaluations(const std::string& casebase,
                                                        const EvaluationFilter& filter) override;
  Result<Counts> Count(const std::string& casebase) override;
  // The inner store's WriteBatch: it runs each op with itself as the Store, in a savepoint.
  Result<std::vector<Status>> WriteBatch(
      const std::vector<std::function<Status(Store&)>>& ops) override;
  // Store's default (collect, then WriteBatch), counted.
  Result<std::vector<Status>> WriteBatchFrom(const BatchSource& next) override;
  Status Backup(const std::string& out_path) override { return inner_->Backup(out_path); }
  Status Checkpoint() override { return inner_->Checkpoint(); }

 private:
  std::unique_ptr<Store> inner_;
  std::vector<std::size_t> collected_;
  std::size_t last_batch_ = 0;  // ops of the WriteBatch call made by WriteBatchFrom
};

}  // namespace bblib::testing
