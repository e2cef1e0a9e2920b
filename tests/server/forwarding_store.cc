#include "tests/server/forwarding_store.h"

namespace bblib::testing {

Result<Schema> ForwardingStore::GetCaseBase(const std::string& casebase) {
  return inner_->GetCaseBase(casebase);
}

Status ForwardingStore::CreateCaseBase(const Schema& schema) {
  return inner_->CreateCaseBase(schema);
}

Status ForwardingStore::AddStateFeature(const std::string& casebase,
                                        const StateFeature& feature) {
  return inner_->AddStateFeature(casebase, feature);
}

Status ForwardingStore::AddPerformanceFeature(const std::string& casebase,
                                              const PerformanceFeature& feature) {
  return inner_->AddPerformanceFeature(casebase, feature);
}

Result<PutReport> ForwardingStore::PutBehavior(const std::string& casebase,
                                               const Behavior& behavior, NamePolicy policy) {
  return inner_->PutBehavior(casebase, behavior, policy);
}

Result<Behavior> ForwardingStore::GetBehavior(const std::string& casebase,
                                              const std::string& name) {
  return inner_->GetBehavior(casebase, name);
}

Result<std::vector<Behavior>> ForwardingStore::ListBehaviors(const std::string& casebase) {
  return inner_->ListBehaviors(casebase);
}

Result<PutReport> ForwardingStore::PutConfiguration(const std::string& casebase,
                                                    const ConfigurationSpec& configuration,
                                                    NamePolicy policy) {
  return inner_->PutConfiguration(casebase, configuration, policy);
}

Result<ConfigurationSpec> ForwardingStore::GetConfiguration(const std::string& casebase,
                                                            const std::string& name) {
  return inner_->GetConfiguration(casebase, name);
}

Result<std::vector<ConfigurationSpec>> ForwardingStore::ListConfigurations(
    const std::string& casebase) {
  return inner_->ListConfigurations(casebase);
}

Result<RecordReport> ForwardingStore::RecordExperiences(
    const std::string& casebase, const std::vector<Experience>& experiences) {
  return inner_->RecordExperiences(casebase, experiences);
}

Result<ApplyReport> ForwardingStore::Apply(const LibraryContent& content) {
  return inner_->Apply(content);
}

Result<LibraryContent> ForwardingStore::Read(const std::string& casebase) {
  return inner_->Read(casebase);
}

Result<ForgetReport> ForwardingStore::Forget(const std::string& casebase,
                                             const std::string& source) {
  return inner_->Forget(casebase, source);
}

Result<std::vector<EvaluationRecord>> ForwardingStore::ListEvaluations(
    const std::string& casebase, const EvaluationFilter& filter) {
  return inner_->ListEvaluations(casebase, filter);
}

Result<Counts> ForwardingStore::Count(const std::string& casebase) {
  return inner_->Count(casebase);
}

Result<std::vector<Status>> ForwardingStore::WriteBatch(
    const std::vector<std::function<Status(Store&)>>& ops) {
  last_batch_ = ops.size();
  return inner_->WriteBatch(ops);
}

Result<std::vector<Status>> ForwardingStore::WriteBatchFrom(const BatchSource& next) {
  last_batch_ = 0;
  Result<std::vector<Status>> results = Store::WriteBatchFrom(next);
  collected_.push_back(last_batch_);
  return results;
}

}  // namespace bblib::testing
