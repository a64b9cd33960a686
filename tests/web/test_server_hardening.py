"""The editor server's guards against hostile requests, over a real uvicorn socket on loopback
(the live_server fixture: 127.0.0.1, an ephemeral port) and at the ASGI level.

Each case is a reproduction from the hardening issue: the 4 MB body limit bypassed by
``Content-Length`` plus ``Transfer-Encoding: chunked``, an upload whose name is too long
for the file system, and ``Host`` values that only looked right before their colon.
"""

from __future__ import annotations

import asyncio
import json
import select
import socket
import threading
import time
from urllib.parse import urlparse

import pytest

from fairspline.web.api import MAX_BODY_BYTES

#: The attack's chunked body: 23 MB, sent in 64 KiB chunks.
CHUNK = b"[0.0, 0.0]," * 6000
ATTACK_BYTES = 23 * 2**20


def _address(live_server):
    u = urlparse(live_server)
    assert u.hostname == "127.0.0.1"
    return u.hostname, u.port


def _read_answer(sock, timeout=10.0):
    """The whole answer (status line, headers, body) of a server that closes the connection."""
    sock.settimeout(timeout)
    data = b""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and len(data) < 1 << 20:
        try:
            part = sock.recv(65536)
        except (ConnectionResetError, TimeoutError):
            break
        if not part:
            break
        data += part
    head, _, body = data.partition(b"\r\n\r\n")
    return head.decode("latin-1"), body


def _status(head):
    return int(head.split(" ", 2)[1])


def _chunked_attack(live_server, headers):
    """Send ``headers`` and then up to 23 MB of chunked body; the answer and the bytes sent.

    The server must answer from the headers alone: the answer is awaited before any of the
    body is sent, and sending stops once the server has closed the connection.
    """
    with socket.create_connection(_address(live_server), timeout=10) as s:
        s.sendall(b"POST /api/interpolate HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                  + headers + b"\r\n")
        # a server reading the body would wait for it: no answer within 10 s fails the test
        readable, _, _ = select.select([s], [], [], 10)
        assert readable, "the server must answer before the body is sent"
        head, body = _read_answer(s)
        sent = 0
        piece = b"%x\r\n%s\r\n" % (len(CHUNK), CHUNK)
        deadline = time.monotonic() + 20
        try:
            while sent < ATTACK_BYTES and time.monotonic() < deadline:
                s.sendall(piece)
                sent += len(piece)
        except OSError:  # BrokenPipe / ConnectionReset: the server closed the connection
            pass
    return head, body, sent


@pytest.mark.parametrize("length", [b"2", b"0", b"99999999"])
def test_content_length_with_a_chunked_body_is_refused_before_the_body_is_read(live_server, length):
    # the attack: "Content-Length: 2" passed the limit, then all 23 MB of the chunked body
    # were read and parsed (the server's memory went from 416 to 682 MB)
    head, body, sent = _chunked_attack(live_server, b"Content-Length: " + length + b"\r\nTransfer-Encoding: chunked\r\n")
    assert _status(head) == 400, head
    assert json.loads(body)["detail"] == "request must carry Content-Length or Transfer-Encoding, not both; got both"
    assert "connection: close" in head.lower()  # RFC 9112 §6.1: the rest of the body is never read
    assert sent < ATTACK_BYTES  # the server closed the connection: sending failed early


@pytest.mark.parametrize("encoding", [b"chunked", b"gzip, chunked", b"identity"])
def test_a_transfer_encoding_without_a_length_is_411_before_the_body_is_read(live_server, encoding):
    head, body, sent = _chunked_attack(live_server, b"Transfer-Encoding: " + encoding + b"\r\n")
    assert _status(head) in (400, 411), head  # h11 itself refuses encodings other than chunked
    if _status(head) == 411:
        assert json.loads(body)["detail"] == "request must carry a Content-Length header; got a chunked body"
    assert sent < ATTACK_BYTES


def test_a_get_with_a_chunked_body_is_refused_too(live_server):
    with socket.create_connection(_address(live_server), timeout=10) as s:
        s.sendall(b"GET /api/info HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 2\r\nTransfer-Encoding: chunked\r\n\r\n")
        head, _ = _read_answer(s)
    assert _status(head) == 400, head


@pytest.mark.parametrize("value", [b"+2", b"1_0", b"0x2", b"-1", b"2 2"])
def test_a_malformed_content_length_is_400(live_server, value):
    with socket.create_connection(_address(live_server), timeout=10) as s:
        s.sendall(b"POST /api/interpolate HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: " + value + b"\r\n\r\n{}")
        head, _ = _read_answer(s)
    assert _status(head) == 400, head  # by h11 or by the limit, never read as a length


def test_a_declared_length_over_the_limit_is_413_before_the_body_is_read(live_server):
    with socket.create_connection(_address(live_server), timeout=10) as s:
        s.sendall(b"POST /api/interpolate HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                  b"Content-Length: %d\r\n\r\n" % (MAX_BODY_BYTES + 1))
        readable, _, _ = select.select([s], [], [], 10)
        assert readable, "the server must answer before the body is sent"
        head, body = _read_answer(s)
    assert _status(head) == 413 and "at most 4194304 bytes" in json.loads(body)["detail"]


# ---------------------------------------------------------------------- counting at the ASGI level
def _run_limited(messages, headers, limit=100):
    """Run BodyLimit(limit) over an app that reads the whole body; (answer messages, body read)."""
    from fairspline.web.app import BodyLimit

    read: list[bytes] = []

    async def app(scope, receive, send):
        while True:
            m = await receive()
            if m["type"] == "http.disconnect":
                raise ConnectionError("client went away")  # what Starlette raises, in spirit
            read.append(m.get("body", b""))
            if not m.get("more_body", False):
                break
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"parsed"})

    queue = list(messages)

    async def receive():
        return queue.pop(0) if queue else {"type": "http.disconnect"}

    sent: list[dict] = []

    async def send(m):
        sent.append(m)

    scope = {"type": "http", "method": "POST", "path": "/api/interpolate", "headers": headers}
    # in a thread of its own: the browser tests' Playwright keeps an event loop running in the
    # main thread for the whole session, where asyncio.run() refuses to start another
    errors: list[BaseException] = []

    def run() -> None:
        try:
            asyncio.run(BodyLimit(app, limit)(scope, receive, send))
        except BaseException as exc:  # noqa: BLE001 - re-raised in the test's thread
            errors.append(exc)

    worker = threading.Thread(target=run)
    worker.start()
    worker.join(timeout=30)
    assert not worker.is_alive(), "the middleware did not finish within 30 s"
    if errors:
        raise errors[0]
    return sent, b"".join(read)


def _parts(n, size):
    return [{"type": "http.request", "body": b"x" * size, "more_body": i < n - 1} for i in range(n)]


def test_the_bytes_received_are_counted_whatever_the_headers_say():
    # a body longer than its Content-Length (a server that did not frame it) stops at the length
    sent, read = _run_limited(_parts(10, 30), [(b"content-length", b"40")])
    assert sent[0]["status"] == 413 and b"Content-Length (40 bytes)" in sent[1]["body"]
    assert len(read) <= 40 and len(sent) == 2  # the application's own answer is dropped
    # no length declared (as HTTP/2 allows): the limit still holds on what arrives
    sent, read = _run_limited(_parts(10, 30), [])
    assert sent[0]["status"] == 413 and b"at most 100 bytes" in sent[1]["body"] and len(read) <= 100
    # within the limit the application reads and answers as usual
    sent, read = _run_limited(_parts(3, 30), [(b"content-length", b"90")])
    assert sent[0]["status"] == 200 and read == b"x" * 90


def test_framing_headers_refused_at_the_asgi_level():
    both = [(b"content-length", b"2"), (b"transfer-encoding", b"chunked")]
    assert _run_limited(_parts(1, 2), both)[0][0]["status"] == 400
    assert _run_limited(_parts(1, 2), [(b"Transfer-Encoding", b"chunked")])[0][0]["status"] == 411
    assert _run_limited(_parts(1, 2), [(b"content-length", b"2"), (b"content-length", b"2")])[0][0]["status"] == 400
    assert _run_limited(_parts(1, 2), [(b"content-length", "２".encode())])[0][0]["status"] == 400
    assert _run_limited(_parts(1, 2), [(b"content-length", b"101")])[0][0]["status"] == 413


# ---------------------------------------------------------------------- upload names
def _upload(name, data=b"x,y\n0,0\n1,2\n3,3\n"):
    import base64

    return {"filename": name, "content_base64": base64.b64encode(data).decode()}


@pytest.mark.parametrize("name", ["a." + "b" * 250, "a." + "b" * 16, "p.c\x00sv", "p.cs v", "p.ç"])
def test_an_extension_the_server_cannot_store_is_400_naming_the_field(client, name):
    # "a." + 250 characters was stored as "upload.bbb...": OSError: File name too long, a 500
    r = client.post("/api/import", json=_upload(name))
    assert r.status_code == 400, r.text
    detail = r.json()["detail"]
    assert detail.startswith("filename must end in an extension naming its format"), detail
    assert len(detail) < 200  # the name is shown shortened


def test_a_long_name_with_a_known_extension_is_read(client):
    r = client.post("/api/import", json=_upload("a" * 250 + ".csv"))
    assert r.status_code == 200 and r.json()["kind"] == "points", r.text
    # a bad file with such a name is named in the message, shortened
    r = client.post("/api/import", json=_upload("a" * 250 + ".json", b"{not json"))
    assert r.status_code == 400 and "aaa...aaa" in r.json()["detail"], r.text


@pytest.mark.parametrize("where", ["directory", "file"])
def test_any_failure_to_store_the_upload_is_400_naming_the_field(client, monkeypatch, where):
    import errno
    import tempfile
    from pathlib import Path

    def fail(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    if where == "directory":
        monkeypatch.setattr(tempfile, "TemporaryDirectory", fail)
    else:
        monkeypatch.setattr(Path, "write_bytes", fail)
    r = client.post("/api/import", json=_upload("p.csv"))
    assert r.status_code == 400, r.text
    assert r.json()["detail"] == ("filename must name a file the server can store for reading; got 'p.csv' "
                                  "(No space left on device)")


def test_an_upload_with_a_long_extension_over_a_real_socket_is_400(live_server):
    import http.client

    conn = http.client.HTTPConnection(*_address(live_server), timeout=10)
    conn.request("POST", "/api/import", body=json.dumps(_upload("a." + "b" * 250)),
                 headers={"Content-Type": "application/json"})
    r = conn.getresponse()
    body = json.loads(r.read())
    conn.close()
    assert r.status == 400 and body["detail"].startswith("filename must"), body


# ---------------------------------------------------------------------- Host
def _get_info(live_server, *host_lines):
    with socket.create_connection(_address(live_server), timeout=10) as s:
        s.sendall(b"GET /api/info HTTP/1.1\r\n" + b"".join(b"Host: " + h + b"\r\n" for h in host_lines)
                  + b"Connection: close\r\n\r\n")
        head, body = _read_answer(s)
    return _status(head), body


@pytest.mark.parametrize("host", [
    b"localhost:80@evil.com", b"localhost:evil", b"user@localhost", b"localhost@evil.com", b"localhost:80:80",
    b"localhost:0", b"localhost:65536", b"127.0.0.1:99999", b"localhost:", b"localhost:+80", b"localhost: 80",
    b"localhost:8765/x", b"localhost#x", b"localhost?x", b"//localhost", b"local host", b"localhost\\evil",
    b"[::1", b"[::1]x", b"[::1]:0", b"[::g]", b"[localhost]", b"::1", b"[::1]:80@evil.com",
])
def test_a_malformed_host_is_refused_whatever_comes_before_its_colon(live_server, host):
    # "localhost:80@evil.com" and "localhost:evil" were served: only the part before the colon was checked
    status, body = _get_info(live_server, host)
    assert status == 400, (host, status)
    detail = json.loads(body)["detail"]  # our refusal, in the API's error shape
    assert detail.startswith("Host must be one of 127.0.0.1, [::1], localhost"), detail
    assert repr(host.decode()) in detail


def test_a_repeated_host_is_refused(live_server):
    status, _ = _get_info(live_server, b"localhost", b"evil.example")
    assert status == 400


@pytest.mark.parametrize("host", [b"localhost", b"localhost:1", b"localhost:65535", b"LOCALHOST:8765", b"127.0.0.1:00080",
                                  b"[::1]", b"[::1]:8765", b"[0:0:0:0:0:0:0:1]"])
def test_well_formed_loopback_hosts_are_served(live_server, host):
    status, body = _get_info(live_server, host)
    if host == b"[0:0:0:0:0:0:0:1]":  # the same address spelt otherwise is not on the list: refused
        assert status == 400
        return
    assert status == 200, (host, body)


def test_the_host_parser_edge_cases():
    from fairspline.web.app import _request_host

    assert _request_host("Editor.LAN:8765") == "editor.lan"
    assert _request_host("[::FFFF:127.0.0.1]:80") == "[::ffff:127.0.0.1]"
    for bad in ("", ":80", "[]", "[::1]]", "localhost:123456", "localhost:٣", "évil", "a@b", "localhost\x00"):
        assert _request_host(bad) is None, bad
