// Parameter binding: a configuration (topology + parameter behavior) evaluated by INPUT name.
#include "graph/parameter_binding.h"

#include <gtest/gtest.h>

#include <cmath>

#include "protocol/bagel_yaml.h"

namespace bblib {
namespace {

// speed = 0.01 * walking_speed.SpeedX + sensor.pitch; height = 2 * posture.BodyHeight.
constexpr char kTopology[] = R"(model: bagel
nodes:
  - {name: walking_speed.SpeedX, type: INPUT, id: 1, outputs: [{name: out1}]}
  - {name: sensor.pitch, type: INPUT, id: 2, outputs: [{name: out1}]}
  - {name: posture.BodyHeight, type: INPUT, id: 3, inputs: [{name: in1, default: 0.3}],
     outputs: [{name: out1}]}
  - {name: speed, type: OUTPUT, id: 4, inputs: [{name: in1, type: SUM}]}
  - {name: height, type: OUTPUT, id: 5, inputs: [{name: in1, type: SUM}]}
edges:
  - {fromNode: walking_speed.SpeedX, fromNodeOutput: out1, toNode: speed, toNodeInput: in1,
     weight: 0.01}
  - {fromNode: sensor.pitch, fromNodeOutput: out1, toNode: speed, toNodeInput: in1, weight: 1}
  - {fromNode: posture.BodyHeight, fromNodeOutput: out1, toNode: height, toNodeInput: in1,
     weight: 2}
)";

Graph Topology() {
  auto graph = ParseBagelGraph(kTopology, "topology.yml");
  EXPECT_TRUE(graph.ok()) << graph.status().ToString();
  return graph.ok() ? graph.value() : Graph{};
}

TEST(ParameterBindingTest, DottedPathsBindToInputNodesByName) {
  ParameterMap parameters = {{"walking_speed.SpeedX", 50}, {"posture.BodyHeight", 0.26},
                             {"gait.StepHeight", 0.05}};
  auto result = EvaluateConfiguration(Topology(), parameters, {{"sensor.pitch", 0.1}});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_DOUBLE_EQ(result->outputs.at("speed"), 0.01 * 50 + 0.1);
  EXPECT_DOUBLE_EQ(result->outputs.at("height"), 2 * 0.26);
  EXPECT_EQ(result->unused, std::vector<std::string>{"gait.StepHeight"});
  EXPECT_TRUE(result->unset.empty());
}

TEST(ParameterBindingTest, UnsetInputsKeepTheirDefaultsAndExtraInputsOverride) {
  auto result = EvaluateConfiguration(Topology(), {{"walking_speed.SpeedX", 50}},
                                      {{"walking_speed.SpeedX", 20}});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_DOUBLE_EQ(result->outputs.at("speed"), 0.2);
  EXPECT_DOUBLE_EQ(result->outputs.at("height"), 2 * 0.3);  // the port's default
  EXPECT_EQ(result->unset, (std::vector<std::string>{"sensor.pitch", "posture.BodyHeight"}));
}

TEST(ParameterBindingTest, PortNamesBindWhenOneInputNodeHasThem) {
  // An index-keyed file names no nodes; its INPUT nodes' ports carry the parameter names.
  const std::string by_port = R"(nodes:
  - {id: 1, type: INPUT, inputs: [{idx: 0, name: walking_speed.SpeedX}]}
  - {id: 2, type: INPUT, outputs: [{name: posture.BodyHeight}]}
  - {id: 3, type: INPUT}
  - {id: 4, type: INPUT}
  - {id: 5, type: OUTPUT, inputs: [{idx: 0, type: SUM}]}
edges:
  - {fromNodeId: 1, fromNodeOutputIdx: 0, toNodeId: 5, toNodeInputIdx: 0, weight: 1}
  - {fromNodeId: 2, fromNodeOutputIdx: 0, toNodeId: 5, toNodeInputIdx: 0, weight: 10}
  - {fromNodeId: 3, fromNodeOutputIdx: 0, toNodeId: 5, toNodeInputIdx: 0, weight: 100}
)";
  auto graph = ParseBagelGraph(by_port, "by_port.yml");
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  auto result = EvaluateConfiguration(
      *graph, {{"walking_speed.SpeedX", 2}, {"posture.BodyHeight", 0.5}}, {{"INPUT3", 0.01}});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_DOUBLE_EQ(result->outputs.at("OUTPUT5"), 2 + 10 * 0.5 + 100 * 0.01);
  EXPECT_EQ(result->unset, std::vector<std::string>{"INPUT4"});
  // "out1" is the output port of INPUT1, INPUT3 and INPUT4: ambiguous.
  EXPECT_EQ(EvaluateConfiguration(*graph, {{"out1", 1}}, {}).status().code(),
            StatusCode::kUnprocessable);
  // A node bound twice (by node name and by port name) is an error.
  EXPECT_EQ(EvaluateConfiguration(*graph, {{"INPUT1", 1}, {"walking_speed.SpeedX", 2}}, {})
                .status()
                .code(),
            StatusCode::kUnprocessable);
}

TEST(ParameterBindingTest, Errors) {
  EXPECT_EQ(EvaluateConfiguration(Topology(), {}, {{"sensor.roll", 1}}).status().code(),
            StatusCode::kUnprocessable);
  EXPECT_EQ(EvaluateConfiguration(Topology(), {{"sensor.pitch", INFINITY}}, {}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_FALSE(EvaluateConfiguration(Graph{}, {}, {}).ok());
}

}  // namespace
}  // namespace bblib
