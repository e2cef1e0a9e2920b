// Import of files into one case base (SPEC sections 2 and 7): bblib library documents (JSON or
// YAML), the paper's YAML (parameter behaviors and configuration evaluations, multi-document,
// with `topology:` and `state:` files resolved next to the importing file) and Bagel graph files
// (a graph behavior named by the file's stem). The result is one CaseBaseContent for the target
// case base, ready for Store::Apply: behaviors a configuration names that the import does not
// define are left for Apply to resolve against the library.
// Thread-safe (pure functions apart from reading the files). Errors name the file, the line
// (where the parser gives one) and the field; nothing is returned on error.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/library.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib {

struct ImportOptions {
  // Source tag of imported aggregates (the operator or run); empty: the importing file's stem.
  std::string source;
};

// What a file holds, decided from its content.
enum class ImportKind { kLibraryDocument, kPaperYaml, kBagelGraph };
ImportKind DetectImportKind(std::string_view text);

// Imports the files in order into content for `target` (the case base's current schema). A bblib
// document must hold a case base named like the target with the same schema (others in it are
// ignored). Returns a LibraryContent with exactly one case base.
Result<LibraryContent> ImportFiles(const std::vector<std::string>& paths, const Schema& target,
                                   const ImportOptions& options);

// Imports one text (an HTTP body, say) labelled `label`. Referenced files cannot be resolved
// (the server must not read its own file system for a client): `state:` must be inline and
// `topology:` must name a behavior.
Result<LibraryContent> ImportText(std::string_view text, const std::string& label,
                                  const Schema& target, const ImportOptions& options);

}  // namespace bblib
