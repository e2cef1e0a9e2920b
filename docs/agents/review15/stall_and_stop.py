#!/usr/bin/env python3
"""Review 15: Receive's recv slices (02263cd) against `bblib serve` (argv[1], default
build-review15/bin/bblib): the read timeout (5 s) still cuts a plain ingest request whose body
stops; 16 such stalled connections cost no CPU (no busy loop: the server's utime+stime over
3 s, from /proc); SIGTERM while they stall ends the process within 2 s. Exit status 1 when a
check fails.

  python3 docs/agents/review15/stall_and_stop.py build-review15/bin/bblib
"""
import os, signal, socket, subprocess, sys, tempfile, time

BIN = sys.argv[1] if len(sys.argv) > 1 else "build-review15/bin/bblib"
PATH = "/v1/casebases/hexapod/experiences"


def start():
    d = tempfile.mkdtemp(prefix="r15_")
    port_file = os.path.join(d, "port")
    p = subprocess.Popen([BIN, "serve", "--db", os.path.join(d, "x.db"), "--port", "0",
                          "--port-file", port_file, "--no-log", "--threads", "32"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(200):
        if os.path.exists(port_file) and open(port_file).read().strip():
            return p, int(open(port_file).read())
        time.sleep(0.05)
    p.kill()
    raise SystemExit("the server did not start")


def cpu(pid):
    f = open("/proc/%d/stat" % pid).read().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


def stalled(port):
    s = socket.create_connection(("127.0.0.1", port))
    s.sendall(("POST %s HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nContent-Type: application/json\r\n"
               "Content-Length: 500\r\n\r\n{\"id\": " % (PATH, port)).encode())
    return s


def main():
    bad = 0
    p, port = start()
    # 1. The read timeout: a 400 with Connection: close after ~5 s.
    s = stalled(port)
    t0 = time.time()
    s.settimeout(10)
    got = b""
    while True:
        c = s.recv(65536)
        if not c:
            break
        got += c
    dt = time.time() - t0
    ok = got.startswith(b"HTTP/1.1 400") and b"Connection: close" in got and 4.9 <= dt <= 5.6
    bad += not ok
    print("stalled body cut after %.2f s: %s %s" % (dt, got.split(b"\r\n")[0].decode(), "ok" if ok else "FAIL"))
    # 2. No busy loop: 16 stalled bodies for 3 s.
    socks = [stalled(port) for _ in range(16)]
    time.sleep(0.3)
    c0 = cpu(p.pid)
    time.sleep(3)
    used = cpu(p.pid) - c0
    ok = used < 0.15
    bad += not ok
    print("server CPU while 16 bodies stall for 3 s: %.2f s %s" % (used, "ok" if ok else "FAIL"))
    # 3. SIGTERM while they stall (a new set, so that none is near its read timeout).
    for x in socks:
        x.close()
    socks = [stalled(port) for _ in range(16)]
    time.sleep(0.5)
    t0 = time.time()
    p.send_signal(signal.SIGTERM)
    try:
        p.wait(timeout=5)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
    dt = time.time() - t0
    ok = dt < 2.0
    bad += not ok
    print("SIGTERM with 16 stalled bodies: exited after %.2f s (status %s) %s" % (dt, p.returncode, "ok" if ok else "FAIL"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
