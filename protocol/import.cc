#include "protocol/import.h"

#include <map>
#include <set>
#include <utility>

#include "protocol/bagel_yaml.h"
#include "protocol/file_paths.h"
#include "protocol/graph_ranges.h"
#include "protocol/library_document.h"
#include "protocol/paper_yaml.h"

namespace bblib {
namespace {

// Collects the parts of all files, refusing a name defined twice with other content.
class ImportCollector {
 public:
  explicit ImportCollector(const Schema& target) { content_.schema = target; }

  Status Add(CaseBaseContent part, const std::string& label) {
    for (auto& behavior : part.behaviors) {
      auto it = behaviors_.find(behavior.name);
      if (it != behaviors_.end()) {
        const Behavior& known = content_.behaviors[it->second.index];
        if (known.Hash() == behavior.Hash()) continue;  // the same behavior again
        return Unprocessable("behavior '" + behavior.name +
                             "' is defined twice with different "
                             "content (in " +
                             it->second.label + " and " + label + ")")
            .With("file", label);
      }
      behaviors_[behavior.name] = {content_.behaviors.size(), label};
      content_.behaviors.push_back(std::move(behavior));
    }
    for (auto& configuration : part.configurations) {
      auto it = configurations_.find(configuration.name);
      if (it != configurations_.end()) {
        const ConfigurationSpec& known = content_.configurations[it->second.index];
        if (known.topology == configuration.topology &&
            known.behaviors == configuration.behaviors &&
            known.merge_type == configuration.merge_type) {
          continue;
        }
        return Unprocessable("configuration '" + configuration.name +
                             "' is defined twice with "
                             "different content (in " +
                             it->second.label + " and " + label + ")")
            .With("file", label);
      }
      configurations_[configuration.name] = {content_.configurations.size(), label};
      content_.configurations.push_back(std::move(configuration));
    }
    for (auto& aggregate : part.aggregates) {
      if (digests_.insert(aggregate.digest).second) {
        content_.aggregates.push_back(std::move(aggregate));
      }
    }
    for (auto& experience : part.experiences) {
      if (experiences_.insert({experience.origin, experience.experience_id}).second) {
        content_.experiences.push_back(std::move(experience));
      }
    }
    return Status::Ok();
  }

  // Within the import, a topology must be a graph behavior and the weighted behaviors parameter
  // behaviors; names the import does not define are left for Store::Apply.
  Status CheckKinds() const {
    for (const auto& c : content_.configurations) {
      const std::string& label = configurations_.at(c.name).label;
      if (const Behavior* t = FindBehavior(c.topology);
          t != nullptr && t->kind != BehaviorKind::kGraph) {
        return Unprocessable("configuration '" + c.name + "': topology '" + c.topology +
                                 "' is not a graph behavior",
                             "/topology")
            .With("file", label);
      }
      for (const auto& [name, weight] : c.behaviors) {
        const Behavior* b = FindBehavior(name);
        if (b != nullptr && b->kind != BehaviorKind::kParameter) {
          return Unprocessable("configuration '" + c.name + "': behavior '" + name +
                                   "' is not a parameter behavior",
                               "/behaviors/" + name)
              .With("file", label);
        }
      }
    }
    return Status::Ok();
  }

  LibraryContent Take() {
    LibraryContent out;
    out.casebases.push_back(std::move(content_));
    return out;
  }

 private:
  struct Origin {
    std::size_t index = 0;
    std::string label;
  };

  const Behavior* FindBehavior(const std::string& name) const {
    if (name.empty()) return nullptr;
    auto it = behaviors_.find(name);
    if (it != behaviors_.end()) return &content_.behaviors[it->second.index];
    for (const auto& b : content_.behaviors) {
      for (const auto& alias : b.aliases) {
        if (alias == name) return &b;
      }
    }
    return nullptr;
  }

  CaseBaseContent content_;
  std::map<std::string, Origin> behaviors_;
  std::map<std::string, Origin> configurations_;
  std::set<std::string> digests_;
  std::set<std::pair<std::string, std::string>> experiences_;
};

std::string JoinNames(const LibraryContent& content) {
  std::string out;
  for (const auto& c : content.casebases) out += (out.empty() ? "" : ", ") + c.schema.name;
  return out.empty() ? "none" : out;
}

// One file's (or text's) content for `target`. `base_dir` empty: no referenced files.
Result<CaseBaseContent> ImportOne(std::string_view text, const std::string& label,
                                  const std::string& base_dir, const Schema& target,
                                  const ImportOptions& options) {
  CaseBaseContent part;
  part.schema = target;
  switch (DetectImportKind(text)) {
    case ImportKind::kLibraryDocument: {
      BBLIB_ASSIGN_OR_RETURN(LibraryContent library, DecodeLibraryDocument(text, label));
      CaseBaseContent* found = library.Find(target.name);
      if (found == nullptr) {
        return Unprocessable("the document has no case base '" + target.name +
                             "' (it has: " + JoinNames(library) + ")")
            .With("file", label);
      }
      if (!(found->schema == target)) {
        std::string differences;
        for (const auto& d : target.Differences(found->schema)) differences += "; " + d;
        return Unprocessable("case base '" + target.name + "' of the document has another schema" +
                             differences)
            .With("file", label);
      }
      return std::move(*found);
    }
    case ImportKind::kBagelGraph: {
      Result<Graph> graph = ParseBagelGraph(text, label);
      if (!graph.ok()) return graph.status().With("file", label);
      Behavior behavior;
      behavior.name = protocol::FileStem(label);
      behavior.kind = BehaviorKind::kGraph;
      behavior.graph = std::move(graph).value();
      Status valid = behavior.Validate();
      if (!valid.ok()) return valid.With("file", label);
      // Declared ranges (a top-level `ranges:` key) travel as the companion behavior.
      BBLIB_ASSIGN_OR_RETURN(DeclaredRanges ranges, ParseDeclaredRanges(text, label));
      if (!ranges.empty()) {
        auto companion = RangesBehavior(behavior.name, ranges);
        if (!companion.ok()) return companion.status().With("file", label);
        part.behaviors.push_back(std::move(companion).value());
      }
      part.behaviors.push_back(std::move(behavior));
      BBLIB_RETURN_IF_ERROR(CheckDeclaredRanges(part, label));
      return part;
    }
    case ImportKind::kPaperYaml: {
      protocol::PaperFile file;
      file.label = label;
      file.base_dir = base_dir;
      file.source = options.source.empty() ? protocol::FileStem(label) : options.source;
      file.text = text;
      BBLIB_RETURN_IF_ERROR(protocol::ReadPaperYaml(file, &part));
      return part;
    }
  }
  return part;
}

}  // namespace

ImportKind DetectImportKind(std::string_view text) {
  if (LooksLikeLibraryDocument(text)) return ImportKind::kLibraryDocument;
  if (LooksLikeBagelGraph(text)) return ImportKind::kBagelGraph;
  return ImportKind::kPaperYaml;
}

Result<LibraryContent> ImportFiles(const std::vector<std::string>& paths, const Schema& target,
                                   const ImportOptions& options) {
  ImportCollector collector(target);
  for (const auto& path : paths) {
    BBLIB_ASSIGN_OR_RETURN(std::string text, protocol::ReadTextFile(path));
    BBLIB_ASSIGN_OR_RETURN(CaseBaseContent part,
                           ImportOne(text, path, protocol::DirName(path), target, options));
    BBLIB_RETURN_IF_ERROR(collector.Add(std::move(part), path));
  }
  BBLIB_RETURN_IF_ERROR(collector.CheckKinds());
  LibraryContent content = collector.Take();
  // Each Bagel file and library document was checked on its own (naming its file); this pass
  // finds a graph and its declared ranges that came from different files.
  std::string files;
  for (const auto& path : paths) files += (files.empty() ? "" : ", ") + path;
  BBLIB_RETURN_IF_ERROR(CheckDeclaredRanges(content.casebases.front(), files));
  return content;
}

Result<LibraryContent> ImportText(std::string_view text, const std::string& label,
                                  const Schema& target, const ImportOptions& options) {
  ImportCollector collector(target);
  BBLIB_ASSIGN_OR_RETURN(CaseBaseContent part, ImportOne(text, label, "", target, options));
  BBLIB_RETURN_IF_ERROR(collector.Add(std::move(part), label));
  BBLIB_RETURN_IF_ERROR(collector.CheckKinds());
  LibraryContent content = collector.Take();
  BBLIB_RETURN_IF_ERROR(CheckDeclaredRanges(content.casebases.front(), label));
  return content;
}

}  // namespace bblib
