#include "protocol/library_document.h"

#include <algorithm>
#include <tuple>

#include "protocol/codec_tree.h"
#include "protocol/graph_ranges.h"
#include "protocol/yaml_tree.h"

namespace bblib {
namespace protocol {
namespace {

constexpr std::size_t kMaxEntries = 100000000;  // the 256 MiB body cap bounds documents first

template <typename T, typename Decode>
Status DecodeEntries(const Json& body, std::string_view key, const std::string& base, Decode decode,
                     std::vector<T>* out) {
  const Json* list = OptionalMember(body, key);
  if (list == nullptr) return Status::Ok();
  std::string field = Pointer(base, key);
  BBLIB_RETURN_IF_ERROR(ExpectArray(*list, field, kMaxEntries));
  out->reserve(list->size());
  for (std::size_t i = 0; i < list->size(); ++i) {
    BBLIB_ASSIGN_OR_RETURN(T item, decode((*list)[i], Pointer(field, i)));
    out->push_back(std::move(item));
  }
  return Status::Ok();
}

Result<CaseBaseContent> DecodeCaseBase(const Json& body, const std::string& base,
                                       const ReadOptions& options, const std::string& label) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, base));
  BBLIB_RETURN_IF_ERROR(CheckKeys(
      body, base,
      {"schema", "behaviors", "configurations", "experiences", "aggregates", "evaluations"}));
  CaseBaseContent out;
  BBLIB_ASSIGN_OR_RETURN(const Json* schema, Member(body, "schema", base));
  BBLIB_ASSIGN_OR_RETURN(out.schema, DecodeSchema(*schema, Pointer(base, "schema"), options));
  const Schema& s = out.schema;
  BBLIB_RETURN_IF_ERROR(DecodeEntries(
      body, "behaviors", base,
      [&](const Json& j, const std::string& f) { return DecodeBehavior(j, f, options, label); },
      &out.behaviors));
  BBLIB_RETURN_IF_ERROR(DecodeEntries(
      body, "configurations", base,
      [&](const Json& j, const std::string& f) {
        return DecodeConfiguration(j, f, options, nullptr);
      },
      &out.configurations));
  BBLIB_RETURN_IF_ERROR(DecodeEntries(
      body, "experiences", base,
      [&](const Json& j, const std::string& f) -> Result<Experience> {
        BBLIB_ASSIGN_OR_RETURN(ExperienceBody e,
                               DecodeExperience(j, f, s, ExperienceForm::kLibrary, options));
        return std::move(e.experience);
      },
      &out.experiences));
  BBLIB_RETURN_IF_ERROR(DecodeEntries(
      body, "aggregates", base,
      [&](const Json& j, const std::string& f) { return DecodeAggregate(j, f, s, options); },
      &out.aggregates));
  // "evaluations" are pooled values for readers: import copies contributions only.
  return out;
}

Result<LibraryContent> DecodeDocumentTree(const Json& body, const ReadOptions& options,
                                          const std::string& label) {
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, ""));
  BBLIB_RETURN_IF_ERROR(CheckKeys(body, "", {"format", "version", "casebases"}));
  BBLIB_ASSIGN_OR_RETURN(std::string format, GetString(body, "format", ""));
  if (format != kLibraryFormatMarker) {
    return Unprocessable("not a bblib library document (format '" + format + "')", "/format");
  }
  BBLIB_ASSIGN_OR_RETURN(const Json* version, Member(body, "version", ""));
  BBLIB_ASSIGN_OR_RETURN(std::int64_t v, AsInteger(*version, "/version", 1, 1000000));
  if (v > kLibraryFormatVersion) {
    return Unprocessable("library document version " + std::to_string(v) +
                             " is newer than this bblib reads (" +
                             std::to_string(kLibraryFormatVersion) + ")",
                         "/version");
  }
  LibraryContent out;
  BBLIB_RETURN_IF_ERROR(DecodeEntries(
      body, "casebases", "",
      [&](const Json& j, const std::string& f) { return DecodeCaseBase(j, f, options, label); },
      &out.casebases));
  for (std::size_t i = 0; i < out.casebases.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (out.casebases[k].schema.name == out.casebases[i].schema.name) {
        return Unprocessable("case base '" + out.casebases[i].schema.name + "' is given twice",
                             Pointer("/casebases", i) + "/schema/name");
      }
    }
  }
  return out;
}

Json EncodeCaseBase(const CaseBaseContent& content, const std::vector<EvaluationRecord>* records) {
  const Schema& schema = content.schema;
  Json out = Json::object();
  out["schema"] = EncodeSchema(schema);

  std::vector<const Behavior*> behaviors;
  for (const auto& b : content.behaviors) behaviors.push_back(&b);
  std::sort(behaviors.begin(), behaviors.end(),
            [](const Behavior* a, const Behavior* b) { return a->name < b->name; });
  out["behaviors"] = Json::array();
  for (const Behavior* b : behaviors) out["behaviors"].push_back(EncodeBehavior(*b));

  std::vector<const ConfigurationSpec*> configurations;
  for (const auto& c : content.configurations) configurations.push_back(&c);
  std::sort(
      configurations.begin(), configurations.end(),
      [](const ConfigurationSpec* a, const ConfigurationSpec* b) { return a->name < b->name; });
  out["configurations"] = Json::array();
  for (const auto* c : configurations) out["configurations"].push_back(EncodeConfiguration(*c));

  std::vector<const Experience*> experiences;
  for (const auto& e : content.experiences) experiences.push_back(&e);
  std::sort(experiences.begin(), experiences.end(), [](const Experience* a, const Experience* b) {
    return std::tie(a->origin, a->experience_id) < std::tie(b->origin, b->experience_id);
  });
  out["experiences"] = Json::array();
  for (const auto* e : experiences) {
    out["experiences"].push_back(EncodeExperience(*e, schema, ExperienceForm::kLibrary));
  }

  std::vector<const Aggregate*> aggregates;
  for (const auto& a : content.aggregates) aggregates.push_back(&a);
  std::sort(aggregates.begin(), aggregates.end(),
            [](const Aggregate* a, const Aggregate* b) { return a->digest < b->digest; });
  out["aggregates"] = Json::array();
  for (const auto* a : aggregates) out["aggregates"].push_back(EncodeAggregate(*a, schema));

  if (records != nullptr) {
    std::vector<const EvaluationRecord*> sorted;
    for (const auto& r : *records) sorted.push_back(&r);
    std::sort(sorted.begin(), sorted.end(),
              [](const EvaluationRecord* a, const EvaluationRecord* b) {
                return std::tie(a->configuration, a->setup, a->context.bins) <
                       std::tie(b->configuration, b->setup, b->context.bins);
              });
    out["evaluations"] = Json::array();
    for (const auto* r : sorted) out["evaluations"].push_back(EncodeEvaluation(*r, schema));
  }
  return out;
}

// Adds "file" and, for a field inside a JSON text of moderate size, its line: JSON is YAML, so
// yaml-cpp (which keeps marks) finds the node the pointer leads to. Only runs on errors.
Status LocateInJson(const Status& status, std::string_view text, const std::string& label) {
  constexpr std::size_t kMaxLocateBytes = 16 << 20;
  Status out = status.With("file", label);
  if (status.details().count("field") == 0 || status.details().count("line") > 0 ||
      text.size() > kMaxLocateBytes) {
    return out;
  }
  auto documents = LoadYamlDocuments(text, label);
  if (!documents.ok() || documents->size() != 1) return out;
  return LocateInYaml(out, documents->front(), label);
}

bool StartsLikeJson(std::string_view text) {
  std::size_t i = 0;
  if (text.substr(0, 3) == "\xef\xbb\xbf") i = 3;  // UTF-8 byte order mark
  while (i < text.size() &&
         (text[i] == ' ' || text[i] == '\n' || text[i] == '\r' || text[i] == '\t')) {
    ++i;
  }
  return i < text.size() && text[i] == '{';
}

}  // namespace
}  // namespace protocol

std::string EncodeLibraryDocument(const LibraryContent& content, DocumentFormat format,
                                  const EvaluationsByCaseBase& evaluations) {
  using protocol::Json;
  std::vector<const CaseBaseContent*> casebases;
  for (const auto& c : content.casebases) casebases.push_back(&c);
  std::sort(casebases.begin(), casebases.end(),
            [](const CaseBaseContent* a, const CaseBaseContent* b) {
              return a->schema.name < b->schema.name;
            });
  Json out = {{"format", kLibraryFormatMarker}, {"version", kLibraryFormatVersion}};
  out["casebases"] = Json::array();
  for (const auto* c : casebases) {
    auto it = evaluations.find(c->schema.name);
    out["casebases"].push_back(
        protocol::EncodeCaseBase(*c, it == evaluations.end() ? nullptr : &it->second));
  }
  if (format == DocumentFormat::kYaml) {
    return "# bblib library document (docs/library_format.md)\n" + protocol::EmitYaml(out);
  }
  return protocol::DumpJson(out, 1) + "\n";
}

namespace {

// Declared graph ranges are checked on every decoded document (docs/graphs.md).
Result<LibraryContent> CheckRanges(Result<LibraryContent> content, const std::string& label) {
  if (!content.ok()) return content;
  for (const auto& casebase : content->casebases) {
    BBLIB_RETURN_IF_ERROR(CheckDeclaredRanges(casebase, label));
  }
  return content;
}

Result<LibraryContent> DecodeLibraryText(std::string_view text, const std::string& label);

}  // namespace

Result<LibraryContent> DecodeLibraryDocument(std::string_view text, const std::string& label) {
  return CheckRanges(DecodeLibraryText(text, label), label);
}

namespace {

Result<LibraryContent> DecodeLibraryText(std::string_view text, const std::string& label) {
  using protocol::Json;
  if (protocol::StartsLikeJson(text)) {
    auto tree = protocol::ParseJson(text);
    if (!tree.ok()) return tree.status().With("file", label);
    auto content = protocol::DecodeDocumentTree(*tree, {}, label);
    if (!content.ok()) return protocol::LocateInJson(content.status(), text, label);
    return content;
  }
  BBLIB_ASSIGN_OR_RETURN(std::vector<YAML::Node> documents,
                         protocol::LoadYamlDocuments(text, label));
  if (documents.size() != 1) {
    return InvalidArgument("a library document is one YAML document, not " +
                           std::to_string(documents.size()))
        .With("file", label);
  }
  BBLIB_ASSIGN_OR_RETURN(Json tree, protocol::YamlToJson(documents[0], label, text.size() + 1000));
  protocol::ReadOptions options;
  options.from_yaml = true;
  auto content = protocol::DecodeDocumentTree(tree, options, label);
  if (!content.ok()) return protocol::LocateInYaml(content.status(), documents[0], label);
  return content;
}

}  // namespace

Result<Schema> DecodeSchemaDocument(std::string_view text, const std::string& label) {
  using protocol::Json;
  if (protocol::StartsLikeJson(text)) {
    auto tree = protocol::ParseJson(text);
    if (!tree.ok()) return tree.status().With("file", label);
    auto schema = protocol::DecodeSchema(*tree, "", {});
    if (!schema.ok()) return protocol::LocateInJson(schema.status(), text, label);
    return schema;
  }
  BBLIB_ASSIGN_OR_RETURN(std::vector<YAML::Node> documents,
                         protocol::LoadYamlDocuments(text, label));
  if (documents.size() != 1) {
    return InvalidArgument("a schema file is one document").With("file", label);
  }
  BBLIB_ASSIGN_OR_RETURN(Json tree, protocol::YamlToJson(documents[0], label, text.size() + 1000));
  protocol::ReadOptions options;
  options.from_yaml = true;
  auto schema = protocol::DecodeSchema(tree, "", options);
  if (!schema.ok()) return protocol::LocateInYaml(schema.status(), documents[0], label);
  return schema;
}

bool LooksLikeLibraryDocument(std::string_view text) {
  using protocol::Json;
  if (protocol::StartsLikeJson(text)) {
    auto tree = protocol::ParseJson(text);
    return tree.ok() && tree->is_object() && tree->contains("format") &&
           (*tree)["format"] == kLibraryFormatMarker;
  }
  auto documents = protocol::LoadYamlDocuments(text, "");
  if (!documents.ok() || documents->size() != 1 || !(*documents)[0].IsMap()) return false;
  try {
    const YAML::Node& root = (*documents)[0];
    for (const auto& entry : root) {
      if (entry.first.IsScalar() && entry.first.Scalar() == "format" && entry.second.IsScalar() &&
          entry.second.Scalar() == kLibraryFormatMarker) {
        return true;
      }
    }
  } catch (const std::exception&) {
    return false;
  }
  return false;
}

}  // namespace bblib
