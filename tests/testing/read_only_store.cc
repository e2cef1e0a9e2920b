#include "tests/testing/read_only_store.h"

namespace bblib::testing {

Result<std::unique_ptr<Store>> OpenReadOnly(const std::string& path) {
  OpenOptions options;
  options.read_only = true;
  options.create = false;
  return OpenStore(path, options);
}

}  // namespace bblib::testing
