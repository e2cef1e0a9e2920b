bblib_add_test(NAME graph_test
  SOURCES evaluator_test.cc interval_analysis_test.cc parameter_binding_test.cc
          declared_ranges_test.cc
  LIBS bblib_graph bblib_protocol bblib_storage)
