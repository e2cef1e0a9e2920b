#!/bin/sh
# Review 15: builds the reproductions against /work/main/build-review15 (configured on an
# export of 02263cd: `mkdir -p /tmp/r15/src && git archive 02263cd | tar -x -C /tmp/r15/src`,
# `cmake -S /tmp/r15/src -B build-review15 -DBBLIB_WERROR=ON && cmake --build build-review15
# --target server_test server_stop_test bblib`).
# Output: /tmp/r15/parser_probe, /tmp/r15/review15_http_test (02263cd) and
# /tmp/r15/review15_http_test_base (the same test linked with 0d9c41e's http_connection.cc and
# http_server_requests.cc, everything else of 02263cd: the baseline for the answer dumps).
set -e
SRC=${SRC:-/tmp/r15/src}
B=${B:-/work/main/build-review15}
HERE=$(cd "$(dirname "$0")" && pwd)
mkdir -p /tmp/r15/base

FLAGS="-O1 -g -std=c++20 -DCPPHTTPLIB_OPENSSL_SUPPORT -DCPPHTTPLIB_ZLIB_SUPPORT -DCPPHTTPLIB_BROTLI_SUPPORT -I$SRC"
nice -n 19 c++ $FLAGS "$HERE/parser_probe.cc" "$SRC/tests/server/httplib_reference.cc" \
  "$SRC/server/plain_request.cc" -lcpp-httplib -lgtest -lgtest_main -pthread -o /tmp/r15/parser_probe

# The baseline: 0d9c41e's two changed sources (http_connection.h only gained a declaration).
if [ ! -f /tmp/r15/base/libbblib_http.a ]; then
  mkdir -p /tmp/r15/base/src/server
  for f in http_connection.cc http_server_requests.cc; do
    git -C /work/main show 0d9c41e:server/$f > /tmp/r15/base/src/server/$f
  done
  for f in http_connection http_server_requests; do
    nice -n 19 c++ $FLAGS -O2 -DNDEBUG -DBBLIB_HAVE_POSTGRES=1 -isystem /usr/include/postgresql -I$B/server/generated -c /tmp/r15/base/src/server/$f.cc -o /tmp/r15/base/$f.cc.o
  done
  cp "$B/server/libbblib_http.a" /tmp/r15/base/libbblib_http.a
  (cd /tmp/r15/base && ar r libbblib_http.a http_connection.cc.o http_server_requests.cc.o)
fi

nice -n 19 c++ $FLAGS -c "$HERE/review15_http_test.cc" -o /tmp/r15/review15_http_test.o
cd "$B/tests/server"
for variant in new base; do
  if [ $variant = new ]; then HTTP=../../server/libbblib_http.a; OUT=/tmp/r15/review15_http_test;
  else HTTP=/tmp/r15/base/libbblib_http.a; OUT=/tmp/r15/review15_http_test_base; fi
  nice -n 19 c++ -O1 -g /tmp/r15/review15_http_test.o CMakeFiles/server_test.dir/server_fixture.cc.o -o $OUT \
    $HTTP ../../server/libbblib_service.a ../testing/libbblib_testing_store.a \
    ../testing/libbblib_testing.a /usr/lib/x86_64-linux-gnu/libgtest.a /usr/lib/x86_64-linux-gnu/libgtest_main.a \
    ../../query/libbblib_query.a ../../protocol/libbblib_protocol.a -lyaml-cpp ../../graph/libbblib_graph.a \
    ../../report/libbblib_report.a ../../storage/libbblib_storage.a -lsqlite3 -lpqxx -lcpp-httplib \
    ../../core/libbblib_core.a /usr/lib/x86_64-linux-gnu/libgtest.a -pthread
done
