#include "protocol/schema_file.h"

#include "protocol/file_paths.h"
#include "protocol/library_document.h"

namespace bblib {

Result<Schema> LoadSchemaFile(const std::string& path) {
  BBLIB_ASSIGN_OR_RETURN(std::string text, protocol::ReadTextFile(path));
  return DecodeSchemaDocument(text, path);
}

}  // namespace bblib
