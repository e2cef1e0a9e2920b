// The paper's YAML (SPEC section 2): `type: parameter behavior` documents and configuration
// evaluations with `topology: file.yml`, `merge type`, `behaviors: {name: weight}` and
// `context evaluations:` (setup, evaluations, failures, state file or map, performance triples).
#include "protocol/paper_yaml.h"

#include <cmath>

#include "core/canonical.h"
#include "core/sha256.h"
#include "core/units.h"
#include "protocol/bagel_yaml.h"
#include "protocol/codec_tree.h"
#include "protocol/file_paths.h"
#include "protocol/yaml_tree.h"

namespace bblib::protocol {
namespace {

constexpr std::int64_t kMaxCount = std::int64_t{1} << 53;

// The member `a` or its underscore spelling `b` ("merge type" / "merge_type").
const Json* Either(const Json& object, std::string_view a, std::string_view b, std::string* key) {
  if (const Json* m = OptionalMember(object, a)) {
    *key = std::string(a);
    return m;
  }
  if (const Json* m = OptionalMember(object, b)) {
    *key = std::string(b);
    return m;
  }
  return nullptr;
}

bool HasFileExtension(const std::string& name) {
  auto ends = [&](std::string_view ext) {
    return name.size() > ext.size() && name.compare(name.size() - ext.size(), ext.size(), ext) == 0;
  };
  return ends(".yml") || ends(".yaml") || ends(".json") || ends(".YML") || ends(".YAML");
}

// Reads one file's documents; every error gets the file, the document index and the line.
class PaperReader {
 public:
  PaperReader(const PaperFile& file, CaseBaseContent* out) : file_(file), out_(out) {}

  Status Read() {
    BBLIB_ASSIGN_OR_RETURN(std::vector<YAML::Node> documents,
                           LoadYamlDocuments(file_.text, file_.label));
    if (documents.empty()) {
      return Unprocessable("no YAML documents").With("file", file_.label);
    }
    for (std::size_t d = 0; d < documents.size(); ++d) {
      if (documents[d].IsNull()) continue;  // an empty document (a trailing ---)
      BBLIB_ASSIGN_OR_RETURN(Json tree,
                             YamlToJson(documents[d], file_.label, file_.text.size() + 1000));
      Status status = ReadDocument(tree, d);
      if (!status.ok()) {
        // Errors from referenced files carry their own file and line.
        if (status.details().count("file") > 0) return status;
        return LocateInYaml(status, documents[d], file_.label).With("document", std::to_string(d));
      }
    }
    return Status::Ok();
  }

 private:
  ReadOptions options_{.from_yaml = true};

  Status ReadDocument(const Json& doc, std::size_t index) {
    BBLIB_RETURN_IF_ERROR(ExpectObject(doc, ""));
    if (doc.contains("type")) return ReadParameterBehavior(doc);
    if (doc.contains("behaviors") || doc.contains("context evaluations") ||
        doc.contains("context_evaluations")) {
      return ReadConfiguration(doc, index);
    }
    return Unprocessable(
        "not a paper document: expected a parameter behavior (type: parameter behavior) or a "
        "configuration evaluation (behaviors, context evaluations)",
        "");
  }

  Status ReadParameterBehavior(const Json& doc) {
    BBLIB_RETURN_IF_ERROR(CheckKeys(doc, "", {"name", "type", "parameters", "aliases"}));
    BBLIB_ASSIGN_OR_RETURN(std::string type, GetString(doc, "type", ""));
    if (type != "parameter behavior" && type != "parameter") {
      return Unprocessable("unknown document type '" + type + "' (known: parameter behavior)",
                           "/type");
    }
    Json body = doc;
    body["type"] = "parameter";
    BBLIB_ASSIGN_OR_RETURN(Behavior behavior, DecodeBehavior(body, "", options_, file_.label));
    out_->behaviors.push_back(std::move(behavior));
    return Status::Ok();
  }

  Status ReadConfiguration(const Json& doc, std::size_t index) {
    BBLIB_RETURN_IF_ERROR(CheckKeys(doc, "",
                                    {"name", "topology", "merge type", "merge_type", "behaviors",
                                     "aliases", "context evaluations", "context_evaluations"}));
    ConfigurationSpec spec;
    BBLIB_ASSIGN_OR_RETURN(spec.name, GetString(doc, "name", "", options_));
    BBLIB_RETURN_IF_ERROR(GetOptionalStrings(doc, "aliases", "", &spec.aliases, options_));
    std::string key;
    if (const Json* merge = Either(doc, "merge type", "merge_type", &key)) {
      BBLIB_ASSIGN_OR_RETURN(spec.merge_type, AsString(*merge, Pointer("", key), options_));
    }
    if (const Json* topology = OptionalMember(doc, "topology")) {
      BBLIB_ASSIGN_OR_RETURN(std::string name, AsString(*topology, "/topology", options_));
      if (HasFileExtension(name)) {
        BBLIB_ASSIGN_OR_RETURN(spec.topology, ReadTopologyFile(name));
      } else {
        spec.topology = name;
      }
    }
    Json body = {{"name", spec.name}, {"merge_type", spec.merge_type}};
    BBLIB_ASSIGN_OR_RETURN(const Json* behaviors, Member(doc, "behaviors", ""));
    body["behaviors"] = *behaviors;
    BBLIB_ASSIGN_OR_RETURN(ConfigurationSpec decoded,
                           DecodeConfiguration(body, "", options_, nullptr));
    spec.behaviors = decoded.behaviors;
    out_->configurations.push_back(spec);
    if (const Json* list = Either(doc, "context evaluations", "context_evaluations", &key)) {
      std::string field = Pointer("", key);
      BBLIB_RETURN_IF_ERROR(ExpectArray(*list, field, 10000000));
      for (std::size_t i = 0; i < list->size(); ++i) {
        BBLIB_RETURN_IF_ERROR(ReadEvaluation((*list)[i], Pointer(field, i), spec.name, index, i));
      }
    }
    return Status::Ok();
  }

  // A `topology: file.yml`: the Bagel graph next to this file becomes a graph behavior named by
  // the file's stem.
  Result<std::string> ReadTopologyFile(const std::string& name) {
    BBLIB_ASSIGN_OR_RETURN(std::string text, ReadReferenced(name, "/topology"));
    std::string path = JoinPath(file_.base_dir, name);
    Result<Graph> graph = ParseBagelGraph(text, path);
    if (!graph.ok()) return graph.status().With("file", path);
    Behavior behavior;
    behavior.name = FileStem(name);
    behavior.kind = BehaviorKind::kGraph;
    behavior.graph = std::move(graph).value();
    Status valid = behavior.Validate();
    if (!valid.ok()) return valid.With("file", path);
    out_->behaviors.push_back(std::move(behavior));
    return FileStem(name);
  }

  Result<std::string> ReadReferenced(const std::string& name, const std::string& field) {
    if (file_.base_dir.empty()) {
      return Unprocessable("referenced files ('" + name + "') cannot be resolved in " +
                               file_.label + ": give the content inline",
                           field);
    }
    std::string path = JoinPath(file_.base_dir, name);
    Result<std::string> text = ReadTextFile(path);
    if (!text.ok()) {
      return Status(StatusCode::kNotFound,
                    "referenced file '" + name + "' not found next to " + file_.label,
                    {{"field", field}, {"referenced", path}});
    }
    return text;
  }

  Status ReadEvaluation(const Json& entry, const std::string& field, const std::string& config,
                        std::size_t document, std::size_t index) {
    BBLIB_RETURN_IF_ERROR(ExpectObject(entry, field));
    BBLIB_RETURN_IF_ERROR(
        CheckKeys(entry, field, {"setup", "evaluations", "failures", "state", "performance"}));
    Aggregate a;
    a.digest = PaperAggregateDigest(file_.text, document, index);
    a.configuration = config;
    a.source = file_.source;
    BBLIB_ASSIGN_OR_RETURN(a.setup, GetString(entry, "setup", field, options_));
    BBLIB_ASSIGN_OR_RETURN(const Json* count, Member(entry, "evaluations", field));
    BBLIB_ASSIGN_OR_RETURN(a.stats.n,
                           AsInteger(*count, Pointer(field, "evaluations"), 1, kMaxCount));
    BBLIB_RETURN_IF_ERROR(
        GetOptionalInteger(entry, "failures", field, 0, a.stats.n, &a.stats.failures));
    BBLIB_ASSIGN_OR_RETURN(const Json* state, Member(entry, "state", field));
    std::vector<double> values;
    BBLIB_RETURN_IF_ERROR(ReadState(*state, Pointer(field, "state"), &values));
    a.context = Context::Discretize(out_->schema, values);
    BBLIB_ASSIGN_OR_RETURN(const Json* performance, Member(entry, "performance", field));
    BBLIB_RETURN_IF_ERROR(
        ReadPerformance(*performance, Pointer(field, "performance"), a.stats.n, &a.stats.features));
    Status valid = a.Validate(out_->schema);
    if (!valid.ok()) {
      auto inner = valid.details().find("field");
      return Status(valid.code(), valid.message(),
                    {{"field", field + (inner == valid.details().end() ? "" : inner->second)}});
    }
    out_->aggregates.push_back(std::move(a));
    return Status::Ok();
  }

  // `state: file.yml` (resolved next to this file) or an inline map feature -> value.
  Status ReadState(const Json& state, const std::string& field, std::vector<double>* values) {
    if (!state.is_string()) return ReadStateMap(state, field, values);
    std::string name = state.get<std::string>();
    BBLIB_ASSIGN_OR_RETURN(std::string text, ReadReferenced(name, field));
    std::string path = JoinPath(file_.base_dir, name);
    BBLIB_ASSIGN_OR_RETURN(std::vector<YAML::Node> documents, LoadYamlDocuments(text, path));
    if (documents.size() != 1) {
      return Unprocessable("a state file holds one YAML document").With("file", path);
    }
    BBLIB_ASSIGN_OR_RETURN(Json tree, YamlToJson(documents[0], path, text.size() + 1000));
    Status status = ReadStateMap(tree, "", values);
    if (!status.ok()) return LocateInYaml(status, documents[0], path);
    return Status::Ok();
  }

  Status ReadStateMap(const Json& state, const std::string& field, std::vector<double>* values) {
    if (!state.is_object()) {
      return InvalidArgument(std::string("expected a state file name or a map of state "
                                         "features, got ") +
                                 JsonTypeName(state),
                             field);
    }
    const Schema& schema = out_->schema;
    values->assign(schema.state.size(), kAbsent);
    for (auto it = state.begin(); it != state.end(); ++it) {
      std::string at = Pointer(field, it.key());
      int index = schema.FindState(it.key());
      if (index < 0) return Unprocessable("unknown state feature '" + it.key() + "'", at);
      auto i = static_cast<std::size_t>(index);
      if (!std::isnan((*values)[i])) {
        return Unprocessable("state feature '" + schema.state[i].name + "' is given twice", at);
      }
      BBLIB_ASSIGN_OR_RETURN((*values)[i], AsNumber(*it, at));
    }
    return Status::Ok();
  }

  // feature: [mean, std, unit] or [mean, std, unit, cycle std]; the std is over the `n`
  // evaluations (population std), so m2 = std^2 * n (FeatureStats::FromAggregate).
  Status ReadPerformance(const Json& performance, const std::string& field, std::int64_t n,
                         std::vector<FeatureStats>* features) {
    BBLIB_RETURN_IF_ERROR(ExpectObject(performance, field));
    const Schema& schema = out_->schema;
    features->assign(schema.performance.size(), FeatureStats{});
    for (auto it = performance.begin(); it != performance.end(); ++it) {
      std::string at = Pointer(field, it.key());
      int index = schema.FindPerformance(it.key());
      if (index < 0) return Unprocessable("unknown performance feature '" + it.key() + "'", at);
      const PerformanceFeature& feature = schema.performance[static_cast<std::size_t>(index)];
      FeatureStats& stats = (*features)[static_cast<std::size_t>(index)];
      if (!stats.empty()) {
        return Unprocessable("performance feature '" + feature.name + "' is given twice", at);
      }
      if (!it->is_array() || it->size() < 3 || it->size() > 4) {
        return InvalidArgument("expected [mean, std, unit] or [mean, std, unit, cycle std]", at);
      }
      BBLIB_ASSIGN_OR_RETURN(double mean, AsNumber((*it)[0], Pointer(at, 0)));
      BBLIB_ASSIGN_OR_RETURN(double std, AsNumber((*it)[1], Pointer(at, 1)));
      BBLIB_ASSIGN_OR_RETURN(std::string unit, AsString((*it)[2], Pointer(at, 2), options_));
      double cycle_std = 0;  // SPEC: 0 when the file gives no fourth element
      if (it->size() == 4) {
        BBLIB_ASSIGN_OR_RETURN(cycle_std, AsNumber((*it)[3], Pointer(at, 3)));
      }
      if (std < 0 || cycle_std < 0) {
        return Unprocessable("a std must be >= 0", Pointer(at, std < 0 ? 1 : 3));
      }
      std::optional<double> factor = UnitFactor(unit, feature.unit);
      if (!factor) {
        return Unprocessable("unit '" + unit + "' of performance feature '" + feature.name +
                                 "' does not convert to '" + feature.unit + "'",
                             Pointer(at, 2));
      }
      stats = FeatureStats::FromAggregate(n, mean * *factor, std * *factor, cycle_std * *factor);
    }
    return Status::Ok();
  }

  const PaperFile& file_;
  CaseBaseContent* out_;
};

}  // namespace

Status ReadPaperYaml(const PaperFile& file, CaseBaseContent* out) {
  PaperReader reader(file, out);
  return reader.Read();
}

std::string PaperAggregateDigest(std::string_view text, std::size_t document, std::size_t entry) {
  std::string data(text);
  data.push_back('\0');
  data += std::to_string(document);
  data.push_back('\0');
  data += std::to_string(entry);
  return Sha256Hex(data);
}

}  // namespace bblib::protocol
