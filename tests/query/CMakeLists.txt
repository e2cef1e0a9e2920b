bblib_add_test(NAME query_test
  SOURCES answer_matchers.cc oracle.cc random_library.cc engine_oracle_test.cc
          hand_computed_test.cc snapshot_update_test.cc concurrency_test.cc cell_codes_test.cc
          prepared_query_test.cc
  LIBS bblib_query Threads::Threads)
