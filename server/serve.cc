#include "server/serve.h"

#include <csignal>
#include <cstdio>
#include <fstream>
#include <pthread.h>
#include <thread>

#include "server/http_guard.h"
#include "server/metrics.h"

namespace bblib {

int RunServe(const ServeOptions& options) {
  // Block the stop signals in every thread; one watcher thread waits for them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  // Refused before the library is opened (or created): HttpServer::Bind checks the same.
  if (!IsLoopbackHost(options.http.host) && options.http.token.empty()) {
    std::fprintf(stderr, "bblib: error: binding %s (not loopback) needs --token so that writes "
                 "are protected\n", options.http.host.c_str());
    return 1;
  }
  Metrics metrics;
  auto service = Service::Open(options.service, &metrics);
  if (!service.ok()) {
    std::fprintf(stderr, "bblib: error: %s\n", service.status().ToString().c_str());
    return 1;
  }
  // What the engine reports for the write connection (--sync as applied, not as asked).
  metrics.SetSynchronous((*service)->synchronous_mode());
  HttpOptions http = options.http;
  http.read_only = options.service.read_only;
  HttpServer server(service->get(), &metrics, http);
  auto port = server.Bind();
  if (!port.ok()) {
    std::fprintf(stderr, "bblib: error: %s\n", port.status().ToString().c_str());
    return 1;
  }
  if (!options.port_file.empty()) {
    std::ofstream out(options.port_file + ".tmp");
    out << *port << "\n";
    out.close();
    std::rename((options.port_file + ".tmp").c_str(), options.port_file.c_str());
  }
  // --db as given, but a PostgreSQL URL without its password.
  std::printf("bblib serving %s (library %s) on http://%s:%d/ (%s)\n",
              RedactedLocation(options.service.db).c_str(), (*service)->uuid().c_str(),
              options.http.host.c_str(), *port,
              options.service.read_only ? "read-only" : "read-write");
  std::fflush(stdout);

  std::thread watcher([&] {
    int received = 0;
    sigwait(&signals, &received);
    std::fprintf(stderr, "bblib serve: signal %d, stopping\n", received);
    server.Stop();
  });
  Status served = server.Serve();
  if (!served.ok()) {
    // Listening failed: wake the watcher so it can be joined.
    pthread_kill(watcher.native_handle(), SIGTERM);
  }
  watcher.join();
  (*service)->Stop();
  if (!served.ok()) {
    std::fprintf(stderr, "bblib: error: %s\n", served.ToString().c_str());
    return 1;
  }
  std::fprintf(stderr, "bblib serve: stopped cleanly\n");
  return 0;
}

}  // namespace bblib
