// libFuzzer target: POST .../experiences bodies (protocol/json_codec.h DecodeExperiencesJson)
// against the reference hexapod schema. Invariants: a refusal is an error with a message; an
// accepted body's experiences are valid for the schema, re-encode (one by one and as a batch)
// to text that decodes to the same experiences, and an inline configuration re-encodes too.
#include <cstddef>
#include <cstdint>

#include "core/schema.h"
#include "protocol/json_codec.h"
#include "tests/fuzz/fuzz_check.h"

namespace bblib::fuzz {
namespace {

void CheckExperiences(std::string_view text) {
  static const Schema schema = ReferenceHexapodSchema();
  Result<ExperienceBatch> decoded = DecodeExperiencesJson(text, schema);
  if (!decoded.ok()) {
    CheckRefusal(decoded.status());
    return;
  }
  FUZZ_CHECK(!decoded->items.empty());
  FUZZ_CHECK(decoded->batch || decoded->items.size() == 1);
  FUZZ_CHECK(decoded->items.size() <= kMaxExperienceBatch);
  std::vector<Experience> experiences;
  for (const ExperienceBody& item : decoded->items) {
    FUZZ_CHECK(item.experience.Validate(schema, /*require_complete=*/true).ok());
    // One experience: encode, decode, encode again gives the same bytes.
    std::string once = EncodeExperienceJson(item.experience, schema);
    Result<ExperienceBatch> again = DecodeExperiencesJson(once, schema);
    CheckReDecodes(again.status(), once);
    FUZZ_CHECK(!again->batch && again->items.size() == 1);
    CheckSameText(once, EncodeExperienceJson(again->items[0].experience, schema));
    if (item.inline_configuration) {
      std::string config = EncodeConfigurationJson(item.inline_configuration->configuration);
      Result<ConfigurationSpec> spec = DecodeConfigurationJson(config);
      CheckReDecodes(spec.status(), config);
      CheckSameText(config, EncodeConfigurationJson(*spec));
      FUZZ_CHECK(spec->name == item.experience.configuration);
    }
    experiences.push_back(item.experience);
  }
  // The batch form keeps every experience, in order.
  std::string batch = EncodeExperienceBatchJson(experiences, schema);
  Result<ExperienceBatch> back = DecodeExperiencesJson(batch, schema);
  CheckReDecodes(back.status(), batch);
  FUZZ_CHECK(back->batch && back->items.size() == experiences.size());
  for (std::size_t i = 0; i < experiences.size(); ++i) {
    CheckSameText(EncodeExperienceJson(experiences[i], schema),
                  EncodeExperienceJson(back->items[i].experience, schema));
  }
}

}  // namespace
}  // namespace bblib::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bblib::fuzz::CheckExperiences(bblib::fuzz::AsText(data, size));
  return 0;
}
