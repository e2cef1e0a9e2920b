// Reading a case base schema file (`bblib init --schema SCHEMA.json|.yml`): the POST
// /v1/casebases body in JSON or the same fields in YAML (DecodeSchemaDocument). Thread-safe.
// Errors: kNotFound for an unreadable file; otherwise the decoder's, naming file, line and field.
#pragma once

#include <string>

#include "core/schema.h"
#include "core/status.h"

namespace bblib {

Result<Schema> LoadSchemaFile(const std::string& path);

}  // namespace bblib
