// SqliteStore: case bases, schema growth, behaviors and configurations.
#include <utility>

#include "storage/sqlite_store.h"
#include "storage/transaction.h"

namespace bblib {

Result<std::vector<Schema>> SqliteStore::ListCaseBases() {
  BBLIB_ASSIGN_OR_RETURN(ReadScope scope, ReadScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(auto names, ListCaseBaseNames(connection_.get()));
  std::vector<Schema> out;
  for (const auto& name : names) {
    BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(name));
    out.push_back(info->schema);
  }
  return out;
}

Result<Schema> SqliteStore::GetCaseBase(const std::string& casebase) {
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  return info->schema;
}

Status SqliteStore::CreateCaseBase(const Schema& schema) {
  BBLIB_RETURN_IF_ERROR(RequireWritable());
  BBLIB_RETURN_IF_ERROR(schema.Validate());
  BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(std::int64_t revision, CaseBaseRevision(connection_.get(), schema.name));
  if (revision >= 0) return Conflict("case base '" + schema.name + "' already exists");
  BBLIB_RETURN_IF_ERROR(InsertCaseBase(connection_.get(), schema));
  return scope.Commit();
}

Status SqliteStore::AddFeature(const std::string& casebase, const StateFeature* state,
                               const PerformanceFeature* performance) {
  BBLIB_RETURN_IF_ERROR(RequireWritable());
  BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  // The grown schema must validate as a whole (names unique across both feature kinds).
  Schema grown = info->schema;
  int position = 0;
  if (state != nullptr) {
    position = static_cast<int>(grown.state.size());
    grown.state.push_back(*state);
  } else {
    position = static_cast<int>(grown.performance.size());
    grown.performance.push_back(*performance);
  }
  BBLIB_RETURN_IF_ERROR(grown.Validate());
  std::int64_t id = info->id;
  casebases_.erase(casebase);  // the cached schema is about to change
  evaluations_.erase(id);      // and with it the width of cached statistics
  BBLIB_RETURN_IF_ERROR(
      AppendFeature(connection_.get(), id, position, state, performance, nullptr));
  return scope.Commit();
}

Status SqliteStore::AddStateFeature(const std::string& casebase, const StateFeature& feature) {
  return AddFeature(casebase, &feature, nullptr);
}

Status SqliteStore::AddPerformanceFeature(const std::string& casebase,
                                          const PerformanceFeature& feature) {
  return AddFeature(casebase, nullptr, &feature);
}

Result<PutReport> SqliteStore::PutBehavior(const std::string& casebase, const Behavior& behavior,
                                           NamePolicy policy) {
  BBLIB_RETURN_IF_ERROR(RequireWritable());
  BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  std::int64_t id = 0;
  BBLIB_ASSIGN_OR_RETURN(PutReport report,
                         PutBehaviorRow(connection_.get(), *info, behavior, policy, &id));
  BBLIB_RETURN_IF_ERROR(scope.Commit());
  return report;
}

Result<Behavior> SqliteStore::GetBehavior(const std::string& casebase, const std::string& name) {
  BBLIB_ASSIGN_OR_RETURN(ReadScope scope, ReadScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  BBLIB_ASSIGN_OR_RETURN(auto id, FindBehaviorId(connection_.get(), info->id, name));
  if (!id) return NotFound("behavior '" + name + "' does not exist in case base '" + casebase + "'");
  return ReadBehaviorRow(connection_.get(), *id);
}

Result<std::vector<Behavior>> SqliteStore::ListBehaviors(const std::string& casebase) {
  BBLIB_ASSIGN_OR_RETURN(ReadScope scope, ReadScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  return ReadBehaviors(connection_.get(), info->id);
}

Result<PutReport> SqliteStore::PutConfiguration(const std::string& casebase,
                                                const ConfigurationSpec& configuration,
                                                NamePolicy policy) {
  BBLIB_RETURN_IF_ERROR(RequireWritable());
  BBLIB_ASSIGN_OR_RETURN(WriteScope scope, WriteScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  std::int64_t id = 0;
  BBLIB_ASSIGN_OR_RETURN(PutReport report, PutConfigurationRow(connection_.get(), *info,
                                                               configuration, policy, nullptr,
                                                               &id));
  BBLIB_RETURN_IF_ERROR(scope.Commit());
  return report;
}

Result<ConfigurationSpec> SqliteStore::GetConfiguration(const std::string& casebase,
                                                        const std::string& name) {
  BBLIB_ASSIGN_OR_RETURN(ReadScope scope, ReadScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  BBLIB_ASSIGN_OR_RETURN(auto ref, Configuration(*info, name));
  if (!ref) {
    return NotFound("configuration '" + name + "' does not exist in case base '" + casebase +
                    "'");
  }
  return ReadConfigurationRow(connection_.get(), ref->id);
}

Result<std::vector<ConfigurationSpec>> SqliteStore::ListConfigurations(
    const std::string& casebase) {
  BBLIB_ASSIGN_OR_RETURN(ReadScope scope, ReadScope::Begin(connection_.get()));
  BBLIB_RETURN_IF_ERROR(RefreshCaches());
  BBLIB_ASSIGN_OR_RETURN(const CaseBaseInfo* info, CaseBase(casebase));
  return ReadConfigurations(connection_.get(), info->id);
}

}  // namespace bblib
