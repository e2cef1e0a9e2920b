#!/bin/sh
# Builds review13_test against build-review3 (server_stop_test's objects and libraries).
# Usage: docs/agents/review13/build.sh && /work/main/build-review3/bin/review13_test
set -e
B=/work/main/build-review3
D=$B/tests/server/CMakeFiles/server_stop_test.dir
cd $D
nice -n 19 /usr/bin/c++ -DBBLIB_BIN_DIR=\"$B/bin\" -DBBLIB_SOURCE_DIR=\"/work/main\" \
  -I/work/main -O2 -g -DNDEBUG -DCPPHTTPLIB_OPENSSL_SUPPORT -DCPPHTTPLIB_ZLIB_SUPPORT \
  -DCPPHTTPLIB_BROTLI_SUPPORT -DGTEST_HAS_PTHREAD=1 -Wall -Wextra -std=c++20 \
  -c /work/main/docs/agents/review13/review13_test.cc -o /tmp/review13_test.o
nice -n 19 /usr/bin/c++ -O2 -g /tmp/review13_test.o server_fixture.cc.o -o $B/bin/review13_test \
  ../../../../server/libbblib_http.a ../../../../server/libbblib_service.a \
  ../../../testing/libbblib_testing_store.a ../../../testing/libbblib_testing.a \
  /usr/lib/x86_64-linux-gnu/libgtest.a /usr/lib/x86_64-linux-gnu/libgtest_main.a \
  ../../../../query/libbblib_query.a ../../../../protocol/libbblib_protocol.a \
  ../../../../graph/libbblib_graph.a /usr/lib/x86_64-linux-gnu/libyaml-cpp.so \
  ../../../../report/libbblib_report.a ../../../../storage/libbblib_storage.a \
  /usr/lib/x86_64-linux-gnu/libsqlite3.so /usr/lib/x86_64-linux-gnu/libpqxx.so \
  /usr/lib/x86_64-linux-gnu/libcpp-httplib.so ../../../../core/libbblib_core.a \
  /usr/lib/x86_64-linux-gnu/libgtest.a -lpthread
