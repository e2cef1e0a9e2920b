#include "protocol/feature_json.h"

#include "protocol/codec_tree.h"

namespace bblib {

Result<FeatureAddition> DecodeFeatureAdditionJson(std::string_view text) {
  using namespace protocol;
  BBLIB_ASSIGN_OR_RETURN(Json body, ParseJson(text));
  BBLIB_RETURN_IF_ERROR(ExpectObject(body, ""));
  BBLIB_RETURN_IF_ERROR(CheckKeys(body, "", {"state_feature", "performance_feature"}));
  const Json* state = OptionalMember(body, "state_feature");
  const Json* performance = OptionalMember(body, "performance_feature");
  if ((state == nullptr) == (performance == nullptr)) {
    return InvalidArgument("give exactly one of state_feature and performance_feature",
                           "/state_feature");
  }
  FeatureAddition addition;
  if (state != nullptr) {
    BBLIB_RETURN_IF_ERROR(DecodeStateFeature(*state, "/state_feature", {}, &addition.state_feature));
    return addition;
  }
  addition.state = false;
  BBLIB_RETURN_IF_ERROR(
      DecodePerformanceFeature(*performance, "/performance_feature", {}, &addition.performance_feature));
  return addition;
}

}  // namespace bblib
