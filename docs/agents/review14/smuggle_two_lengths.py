#!/usr/bin/env python3
"""Review 14: two Content-Length headers whose first is "0" (and lengths cpp-httplib does not see).

Starts `bblib serve` of a build (argv[1], default build-review14/bin/bblib) with a write token,
sends each case on a new connection, and prints the answers' status lines and whether the server
closed the connection. Each case's "body" is a whole second request (GET /v1/casebases): a server
that refuses the ambiguous framing must answer once and end the connection; any second answer is
the body parsed as a request (request smuggling: a front end that frames by the other length sends
it as part of the first request). Exit status 1 when any case is answered twice or its first
answer does not say Connection: close (the server's keep-alive timeout, 1 s, ends every
connection soon anyway, so the close itself is not the test).

  python3 docs/agents/review14/smuggle_two_lengths.py build-review14/bin/bblib
"""
import os, socket, subprocess, sys, tempfile, time

BIN = sys.argv[1] if len(sys.argv) > 1 else "build-review14/bin/bblib"
TOKEN = "write-token"


def start():
    d = tempfile.mkdtemp(prefix="r14_")
    port_file = os.path.join(d, "port")
    p = subprocess.Popen([BIN, "serve", "--db", os.path.join(d, "x.db"), "--port", "0",
                          "--port-file", port_file, "--token", TOKEN, "--no-log"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(200):
        if os.path.exists(port_file):
            return p, int(open(port_file).read())
        time.sleep(0.05)
    p.kill()
    raise SystemExit("the server did not start")


def exchange(port, data, wait=1.5):
    s = socket.create_connection(("127.0.0.1", port))
    s.sendall(data)
    s.settimeout(wait)
    got, closed = b"", False
    end = time.time() + wait
    while time.time() < end:
        try:
            chunk = s.recv(65536)
        except socket.timeout:
            break
        except ConnectionResetError:
            closed = True
            break
        if not chunk:
            closed = True
            break
        got += chunk
    s.close()
    return parse(got), closed, got


def parse(raw):
    """The answers in `raw`: (status line, says Connection: close), by their Content-Length."""
    out = []
    while raw:
        end = raw.find(b"\r\n\r\n")
        if end < 0:
            break
        head = raw[:end].decode(errors="replace").split("\r\n")
        length = 0
        for h in head[1:]:
            name, _, value = h.partition(":")
            if name.lower() == "content-length":
                length = int(value.strip())
        out.append((head[0], "Connection: close" in head[1:]))
        raw = raw[end + 4 + length:]
    return out


def main():
    p, port = start()
    host = "Host: 127.0.0.1:%d\r\n" % port
    auth = "Authorization: Bearer %s\r\n" % TOKEN
    smuggled = ("GET /v1/casebases HTTP/1.1\r\n" + host + auth + "\r\n").encode()
    n = len(smuggled)
    ingest = "POST /v1/casebases/hexapod/experiences HTTP/1.1\r\n"
    cases = [
        ("A POST ingest, CL 0 then CL n (new 400)",
         ingest + host + auth + "Content-Type: application/json\r\n"
         "Content-Length: 0\r\nContent-Length: %d\r\n\r\n" % n),
        ("B POST ingest, no token (401), CL 0 then CL n",
         ingest + host + "Content-Type: application/json\r\n"
         "Content-Length: 0\r\nContent-Length: %d\r\n\r\n" % n),
        ("C GET, CL 0 then CL n (new 400)",
         "GET /v1/casebases HTTP/1.1\r\n" + host + auth +
         "Content-Length: 0\r\ncontent-length: %d\r\n\r\n" % n),
        ("D POST query, CL 0 then CL n, bad Host (403)",
         "POST /v1/casebases/hexapod/query HTTP/1.1\r\nHost: evil.example\r\n" + auth +
         "Content-Type: application/json\r\nContent-Length: 0\r\nContent-Length: %d\r\n\r\n" % n),
        ("E (pre-existing) GET, second length on a bare-LF line (cpp-httplib skips the line)",
         "GET /v1/casebases HTTP/1.1\r\n" + host + auth +
         "Content-Length: 0\r\nContent-Length: %d\n\r\n" % n),
        ("F (pre-existing) GET, 'Content-Length :' (space before the colon)",
         "GET /v1/casebases HTTP/1.1\r\n" + host + auth + "Content-Length : %d\r\n\r\n" % n),
        ("H control: POST ingest, one list 'Content-Length: 0, n' (closes)",
         ingest + host + auth + "Content-Type: application/json\r\n"
         "Content-Length: 0, %d\r\n\r\n" % n),
        ("G control: POST ingest, CL n then CL 0 (closes)",
         ingest + host + auth + "Content-Type: application/json\r\n"
         "Content-Length: %d\r\nContent-Length: 0\r\n\r\n" % n),
    ]
    bad = 0
    try:
        for name, head in cases:
            answers, closed, raw = exchange(port, head.encode() + smuggled)
            # A refusal of ambiguous framing answers once, with Connection: close.
            smuggling = len(answers) > 1 or not (answers and answers[0][1])
            if smuggling:
                bad += 1
            print("%-84s %s%s" % (name, ["%s%s" % (s, " [Connection: close]" if c else "")
                                        for s, c in answers],
                  "  <-- body parsed as a request" if len(answers) > 1 else ""))
    finally:
        p.terminate()
        p.wait()
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
