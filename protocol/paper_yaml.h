// Internal to protocol/: the paper's YAML (SPEC section 2), one file of documents into parts of
// a case base's content. Used by import.cc. Thread-safe apart from reading referenced files.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/library.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib::protocol {

struct PaperFile {
  std::string label;     // path of the file, for errors
  std::string base_dir;  // directory that referenced files are resolved in; empty: none allowed
  std::string source;    // source tag of the aggregates
  std::string_view text;
};

// Reads every document of the file into `out` (behaviors, configurations, aggregates; graph
// behaviors of referenced topology files). `out->schema` is the target schema.
Status ReadPaperYaml(const PaperFile& file, CaseBaseContent* out);

// The digest of an imported aggregate: SHA-256 over the file's bytes, a NUL, the document index,
// a NUL and the entry index (decimal), so importing one file twice counts nothing twice.
std::string PaperAggregateDigest(std::string_view text, std::size_t document, std::size_t entry);

}  // namespace bblib::protocol
