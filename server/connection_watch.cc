#include "server/connection_watch.h"

#include <dirent.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <pthread.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <set>
#include <vector>
#include <string_view>
#include <utility>

namespace bblib {

namespace {

using Clock = std::chrono::steady_clock;

std::int64_t Ns(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

std::string Peer(std::string_view addr, int port) {
  std::string out(addr);
  out += ':';
  out += std::to_string(port);
  return out;
}

// Calls `fn(fd, peer)` for each socket of this process whose local port is `port` and that has a
// peer ("addr:port" as cpp-httplib's remote_addr and remote_port spell it: getnameinfo's numeric
// host). The listening socket has no peer; a client socket of this process has its own port.
// `fd` is a duplicate made before the socket is looked at, and closed after `fn`: a number
// closed and reused meanwhile by another thread (a connection ending, a new one accepted, a
// database socket) is never looked at as one socket and acted on as another.
template <typename Fn>
void ForEachAccepted(int port, Fn&& fn) {
  std::vector<int> numbers;  // read first: the duplicates below must not join the listing
  if (DIR* fds = ::opendir("/proc/self/fd")) {
    const int own = ::dirfd(fds);
    while (dirent* entry = ::readdir(fds)) {
      char* end = nullptr;
      const long number = std::strtol(entry->d_name, &end, 10);
      if (end == entry->d_name || *end != '\0' || number == own) continue;
      numbers.push_back(static_cast<int>(number));
    }
    ::closedir(fds);
  }
  for (const int number : numbers) {
    const int fd = ::fcntl(number, F_DUPFD_CLOEXEC, 0);
    if (fd < 0) continue;  // closed meanwhile
    struct stat info {};
    sockaddr_storage local{};
    socklen_t length = sizeof(local);
    int local_port = -1;
    if (::fstat(fd, &info) == 0 && S_ISSOCK(info.st_mode) &&
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &length) == 0) {
      if (local.ss_family == AF_INET) {
        local_port = ntohs(reinterpret_cast<const sockaddr_in*>(&local)->sin_port);
      } else if (local.ss_family == AF_INET6) {
        local_port = ntohs(reinterpret_cast<const sockaddr_in6*>(&local)->sin6_port);
      }
    }
    sockaddr_storage peer{};
    length = sizeof(peer);
    char host[NI_MAXHOST];
    char service[NI_MAXSERV];
    if (local_port == port &&
        ::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &length) == 0 &&
        ::getnameinfo(reinterpret_cast<sockaddr*>(&peer), length, host, sizeof(host), service,
                      sizeof(service), NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
      fn(fd, Peer(host, std::atoi(service)));
    }
    ::close(fd);
  }
}

struct ThreadSlot {
  const void* owner = nullptr;
  void* slot = nullptr;
};
thread_local ThreadSlot tls_slot;

}  // namespace

void ConnectionWatch::CloseForStop(int port) {
  // The flag first (CloseHandlers may have set it earlier), then each slot under its lock: a
  // worker that took its slot lock before us is in kHandling when we look (and keeps its
  // connection); one after us sees the flag and refuses (Handling).
  CloseHandlers();
  // Every slot stays locked while the connections are shut down, so no worker moves between
  // our look at its phase and the shutdown: a connection seen handling keeps its reads, and a
  // worker that refuses after the look has its refusal sent all the same (the server's stream
  // sends to a socket whose reads are shut down, server/http_connection.h).
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::unique_lock<std::mutex>> held;
  std::set<std::string> handling;  // peers whose answer is still to be written
  for (Slot& slot : slots_) {
    held.emplace_back(slot.mutex);
    if (!slot.peer.empty() && slot.phase.load(std::memory_order_acquire) == kHandling) {
      handling.insert(slot.peer);
    }
  }
  ForEachAccepted(port, [&handling](int fd, const std::string& peer) {
    if (handling.count(peer) == 0) (void)::shutdown(fd, SHUT_RD);
  });
}

void ConnectionWatch::Start(int port) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (thread_.joinable() || timeout_.count() <= 0) return;
  port_ = port;
  stopping_ = false;
  thread_ = std::thread([this] { Run(); });
}

void ConnectionWatch::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

ConnectionWatch::Slot* ConnectionWatch::Own() {
  Slot* slot = static_cast<Slot*>(tls_slot.slot);
  if (tls_slot.owner != this || slot == nullptr) {
    std::lock_guard<std::mutex> lock(mutex_);
    slot = &slots_.emplace_back();
    tls_slot = {this, slot};
  }
  return slot;
}

void ConnectionWatch::Set(const std::string& addr, int port, Phase phase,
                          std::chrono::nanoseconds allowance) {
  // Kept without a request timeout too: CloseForStop needs each worker's peer and phase.
  if (addr.empty() || port < 0) return;  // (cpp-httplib's own 400s)
  Slot* slot = Own();
  const std::string peer = Peer(addr, port);  // short: no allocation
  // Peer, deadline and phase change together: a scan never pairs a new peer with an old
  // deadline.
  std::lock_guard<std::mutex> lock(slot->mutex);
  if (slot->peer != peer) slot->peer = peer;
  slot->deadline_ns = Ns(Clock::now() + allowance);
  slot->phase.store(phase, std::memory_order_release);
}

void ConnectionWatch::RequestStarted(const std::string& addr, int port, std::size_t body_length) {
  // 1 s more per MiB declared (the caller caps it at the largest body a route takes): a slow
  // link may send a large import at 1 MiB/s.
  Set(addr, port, kBody, timeout_ + std::chrono::seconds(body_length >> 20));
}

bool ConnectionWatch::Handling() {
  if (tls_slot.owner != this || tls_slot.slot == nullptr) {
    return !handlers_closed_.load(std::memory_order_seq_cst);  // no peer reported (see Set)
  }
  Slot* slot = static_cast<Slot*>(tls_slot.slot);
  std::lock_guard<std::mutex> lock(slot->mutex);
  // A refusal's 503 is an answer too: written whole if CloseForStop has not shut this
  // connection yet (it keeps connections in kHandling), else not at all.
  const bool open = !handlers_closed_.load(std::memory_order_seq_cst);
  slot->phase.store(kHandling, std::memory_order_release);
  return open;
}

void ConnectionWatch::Answered(const std::string& addr, int port) {
  Set(addr, port, kWaiting, timeout_ + idle_);  // the idle wait does not count (see the header)
}

void ConnectionWatch::ConnectionEnded() {
  if (tls_slot.owner != this || tls_slot.slot == nullptr) return;
  Slot* slot = static_cast<Slot*>(tls_slot.slot);
  std::lock_guard<std::mutex> lock(slot->mutex);
  slot->peer.clear();
  slot->phase.store(kWaiting, std::memory_order_release);
}

void ConnectionWatch::Run() {
  (void)pthread_setname_np(pthread_self(), "bblib-watch");
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    wake_.wait_for(lock, std::chrono::milliseconds(250));
    if (stopping_) break;
    lock.unlock();
    Scan();
    lock.lock();
  }
}

void ConnectionWatch::Scan() {
  const auto now = Clock::now();
  // The workers' connections: peer -> (phase, deadline).
  std::map<std::string, std::pair<int, std::int64_t>> served;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (Slot& slot : slots_) {
      std::lock_guard<std::mutex> peer_lock(slot.mutex);
      if (slot.peer.empty()) continue;
      const std::pair<int, std::int64_t> state = {slot.phase.load(std::memory_order_acquire),
                                                  slot.deadline_ns};
      // Two slots naming one peer (its port reused by a new connection before a worker reported
      // the old one ended): the one handling, else the later deadline.
      auto [it, fresh] = served.emplace(slot.peer, state);
      if (!fresh && it->second.first != kHandling &&
          (state.first == kHandling || state.second > it->second.second)) {
        it->second = state;
      }
    }
  }
  std::set<std::string> present;
  ForEachAccepted(port_, [&](int fd, const std::string& peer) {
    present.insert(peer);
    bool late = false;
    if (auto it = served.find(peer); it != served.end()) {
      late = it->second.first != kHandling && Ns(now) > it->second.second;
    } else {
      auto [seen, fresh] = first_seen_.emplace(peer, now);
      int unread = 0;
      const bool queued = ::ioctl(fd, FIONREAD, &unread) == 0 && unread > 0;
      late = !fresh && !queued && now - seen->second > timeout_;
    }
    if (late) {
      (void)::shutdown(fd, SHUT_RDWR);
      cut_.fetch_add(1, std::memory_order_relaxed);
    }
  });
  for (auto it = first_seen_.begin(); it != first_seen_.end();) {
    it = present.count(it->first) != 0 ? std::next(it) : first_seen_.erase(it);
  }
}

}  // namespace bblib
