#!/bin/sh
# Review 14: builds the reproductions against /work/main/build-review14 (configured on an export
# of 3554491 in /tmp/r14/src: `git archive 3554491 | tar -x -C /tmp/r14/src`, then
# `cmake -S /tmp/r14/src -B build-review14 -DBBLIB_WERROR=ON && cmake --build build-review14
# --target server_test bblib`). Output: /tmp/r14/parser_probe, /tmp/r14/review14_http_test.
set -e
SRC=${SRC:-/tmp/r14/src}
B=${B:-/work/main/build-review14}
HERE=$(dirname "$0")

FLAGS="-O1 -g -std=c++20 -DCPPHTTPLIB_OPENSSL_SUPPORT -DCPPHTTPLIB_ZLIB_SUPPORT -DCPPHTTPLIB_BROTLI_SUPPORT -I$SRC"
nice -n 19 c++ $FLAGS "$HERE/parser_probe.cc" "$SRC/tests/server/httplib_reference.cc" \
  "$SRC/server/plain_request.cc" -lcpp-httplib -lgtest -lgtest_main -pthread -o /tmp/r14/parser_probe
nice -n 19 c++ $FLAGS -c "$HERE/review14_http_test.cc" -o /tmp/r14/review14_http_test.o
cd "$B/tests/server"
nice -n 19 c++ -O1 -g /tmp/r14/review14_http_test.o CMakeFiles/server_test.dir/server_fixture.cc.o -o /tmp/r14/review14_http_test \
  ../../server/libbblib_http.a ../../server/libbblib_service.a ../testing/libbblib_testing_store.a \
  ../testing/libbblib_testing.a /usr/lib/x86_64-linux-gnu/libgtest.a /usr/lib/x86_64-linux-gnu/libgtest_main.a \
  ../../query/libbblib_query.a ../../protocol/libbblib_protocol.a -lyaml-cpp ../../graph/libbblib_graph.a \
  ../../report/libbblib_report.a ../../storage/libbblib_storage.a -lsqlite3 -lpqxx -lcpp-httplib \
  ../../core/libbblib_core.a /usr/lib/x86_64-linux-gnu/libgtest.a -pthread
