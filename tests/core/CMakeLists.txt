bblib_add_test(NAME core_test
  SOURCES schema_test.cc stats_test.cc behavior_test.cc sha256_test.cc maturity_test.cc maturity_summary_test.cc
  LIBS bblib_core)
