#include "core/library.h"

namespace bblib {

CaseBaseContent* LibraryContent::Find(const std::string& casebase) {
  for (auto& content : casebases) {
    if (content.schema.name == casebase) return &content;
  }
  return nullptr;
}

}  // namespace bblib
