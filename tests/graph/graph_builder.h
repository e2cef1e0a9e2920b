// Test helper: builds canonical Graphs in code (nodes by id, edges by port index).
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/graph.h"
#include "protocol/bagel_yaml.h"

namespace bblib::testing_graph {

class GraphBuilder {
 public:
  // An INPUT node without an input port (its value passes through unchanged).
  GraphBuilder& Input(std::int64_t id, const std::string& name) {
    graph_.nodes.push_back({id, name, "INPUT", {}, {"out1"}, ""});
    return *this;
  }
  // A node with `ports` input ports, all of merge `merge` with `bias` and `default_value`.
  GraphBuilder& Node(std::int64_t id, const std::string& type, int ports = 1,
                     MergeType merge = MergeType::kSum, double bias = 0, double default_value = 0) {
    GraphNode node{id, type + std::to_string(id), type, {}, {"out1"}, ""};
    for (int p = 0; p < ports; ++p) {
      node.inputs.push_back({"in" + std::to_string(p + 1), bias, default_value, merge});
    }
    graph_.nodes.push_back(node);
    return *this;
  }
  GraphBuilder& Output(std::int64_t id, const std::string& name,
                       MergeType merge = MergeType::kSum, double bias = 0) {
    graph_.nodes.push_back({id, name, "OUTPUT", {{"in1", bias, 0, merge}}, {}, ""});
    return *this;
  }
  GraphBuilder& Edge(std::int64_t from, std::int64_t to, int to_input = 0, double weight = 1,
                     bool recurrent = false) {
    graph_.edges.push_back({from, 0, to, to_input, weight, recurrent});
    return *this;
  }
  GraphNode& Last() { return graph_.nodes.back(); }
  Graph Build() {
    Graph graph = graph_;
    graph.Canonicalize();
    return graph;
  }

 private:
  Graph graph_;
};

inline Graph LoadFixture(const std::string& name) {
  std::ifstream in(std::string(BBLIB_TEST_DATA_DIR) + "/bagel/" + name);
  std::stringstream text;
  text << in.rdbuf();
  Result<Graph> graph = ParseBagelGraph(text.str(), name);
  return graph.ok() ? graph.value() : Graph{};
}

}  // namespace bblib::testing_graph
