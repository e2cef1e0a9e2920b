#!/usr/bin/env python3
"""Review 15: lengths that 674874e's CheckHeaderBytes still lets cpp-httplib hide or misread.

Starts `bblib serve` of a build (argv[1], default build-review15/bin/bblib) with a write token.
Each case is a GET whose "body", framed by a length that a lenient front end may read, is a
whole second request (GET /v1/casebases with the token). A server that refuses the framing
answers once with Connection: close; two answers mean the body ran as a request (smuggling).
Cases A-C are 674874e's own forms (refused at 02263cd: controls); D-H are not. Exit status 1
when any of D-H is answered twice (the expected result at 02263cd, i.e. the finding holds).

  python3 docs/agents/review15/smuggle_hidden_lengths.py build-review15/bin/bblib
"""
import os, socket, subprocess, sys, tempfile, time

BIN = sys.argv[1] if len(sys.argv) > 1 else "build-review15/bin/bblib"
TOKEN = "write-token"


def start():
    d = tempfile.mkdtemp(prefix="r15_")
    port_file = os.path.join(d, "port")
    p = subprocess.Popen([BIN, "serve", "--db", os.path.join(d, "x.db"), "--port", "0",
                          "--port-file", port_file, "--token", TOKEN, "--no-log"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(200):
        if os.path.exists(port_file) and open(port_file).read().strip():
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
    out = []
    raw = got
    while raw:
        e = raw.find(b"\r\n\r\n")
        if e < 0:
            break
        head = raw[:e].decode(errors="replace").split("\r\n")
        length = 0
        for h in head[1:]:
            name, _, value = h.partition(":")
            if name.lower() == "content-length":
                length = int(value.strip())
        out.append((head[0], "Connection: close" in head[1:]))
        raw = raw[e + 4 + length:]
    return out, closed


def main():
    p, port = start()
    host = "Host: 127.0.0.1:%d\r\n" % port
    auth = "Authorization: Bearer %s\r\n" % TOKEN
    smuggled = ("GET /v1/casebases HTTP/1.1\r\n" + host + auth + "\r\n").encode()
    n = len(smuggled)
    get = "GET /v1/health HTTP/1.1\r\n" + host
    cases = [
        ("A control: 'Content-Length : n' (674874e)", get + "Content-Length : %d\r\n" % n, False),
        ("B control: bare LF line (674874e)", get + "Content-Length: %d\n" % n, False),
        ("C control: folded line (674874e)", get + "X-A: a\r\n Content-Length: %d\r\n" % n, False),
        ("D VT before the colon 'Content-Length\\v: n'", get + "Content-Length\x0b: %d\r\n" % n, True),
        ("E FF before the colon 'Content-Length\\f: n'", get + "Content-Length\x0c: %d\r\n" % n, True),
        ("F CR before the colon 'Content-Length\\r: n'", get + "Content-Length\r: %d\r\n" % n, True),
        ("G NUL in the name 'Content-Length\\0: n'", get + "Content-Length\x00: %d\r\n" % n, True),
        ("H bare CR as a line end 'X: a\\rContent-Length: n'",
         get + "X-A: a\rContent-Length: %d\r\n" % n, True),
    ]
    found = 0
    try:
        for name, head, finding in cases:
            answers, closed = exchange(port, (head + "\r\n").encode() + smuggled)
            twice = len(answers) > 1
            if finding and twice:
                found += 1
            print("%-52s %s%s" % (name, ["%s%s" % (s, " [close]" if c else "") for s, c in answers],
                                  "  <-- body ran as a request" if twice else ""))
    finally:
        p.terminate()
        p.wait()
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
