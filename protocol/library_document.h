// bblib's own library document (docs/library_format.md), in JSON or YAML: a format marker and
// version, and per case base its schema, behaviors, configurations and contributions
// (experiences and imported aggregates), optionally with the pooled evaluations for readers
// (ignored on import). Encoding is deterministic (case bases, behaviors and configurations
// sorted by name, experiences by (origin, experience_id), aggregates by digest; sorted keys;
// shortest round-trip numbers), so exporting twice gives the same bytes, and decoding an encoded
// content gives it back exactly (bit-exact doubles) in the sorted order.
// Thread-safe (pure functions); errors name the file label, the line (YAML) and the field.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "core/evaluation.h"
#include "core/library.h"
#include "core/schema.h"
#include "core/status.h"

namespace bblib {

inline constexpr const char* kLibraryFormatMarker = "bblib-library";
inline constexpr int kLibraryFormatVersion = 1;

enum class DocumentFormat { kJson, kYaml };

// Pooled evaluations to add for readers, by case base name (may be empty).
using EvaluationsByCaseBase = std::map<std::string, std::vector<EvaluationRecord>>;

std::string EncodeLibraryDocument(const LibraryContent& content, DocumentFormat format,
                                  const EvaluationsByCaseBase& evaluations = {});

// Decodes a document in either format (JSON when the text starts with '{'). `label` names the
// source in errors (details "file").
Result<LibraryContent> DecodeLibraryDocument(std::string_view text, const std::string& label);

// A case base schema file (`bblib init --schema`): the POST /v1/casebases body in JSON, or the
// same fields in YAML. Validated; errors name the file, line (YAML) and field.
Result<Schema> DecodeSchemaDocument(std::string_view text, const std::string& label);

// True when the text is a bblib library document (has the format marker at the top level).
bool LooksLikeLibraryDocument(std::string_view text);

}  // namespace bblib
