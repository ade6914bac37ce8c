"""The server's resource limits measured against a real server (``python -m app``) on localhost.

Parts (``--part``, default every one, in this order):

- ``stall``: a session client that sends a revision every 0.1 s and never reads, for
  ``--stall-seconds`` (60): the server's RSS before, at the end and at its peak, and when the
  server closed the connection. Run twice: with the send timeout longer than the run (the
  queue limit alone bounds memory), then with the default timeout (the server closes).
- ``upload``: a 1 GiB body to ``POST /api/fields``, chunked (no Content-Length) and declared:
  the answer, the bytes the server took before answering and its peak RSS growth.
- ``bomb``: an NPZ of 0.8 MB whose velocity inflates to 800 MB: the answer and the RSS growth.
- ``flood``: one session's latency (send to ``done`` of a small 2D scene, one revision after
  another) when alone and while another client sends 1.7 MB scene messages back to back
  (a separate process) and reads what it gets; the two in turns (``--flood-rounds`` pairs of
  ``--flood-seconds``), the flooder paused between, so that both see the same background load.
  A quiet phase starts once the server and its children (the session's heavy-work process)
  are idle; the flooder's revisions solved during the flooded phases are counted too.

Peak RSS is the kernel's high-water mark (``VmHWM``), reset before each measurement through
``/proc/<pid>/clear_refs``. ``--server-path DIR`` runs the server from another checkout's
``backend/`` (on ``PYTHONPATH``) to measure a base revision the same way.

Usage::

    .venv/bin/python bench/security_resources.py
    .venv/bin/python bench/security_resources.py --part flood --flood-seconds 20
"""

from __future__ import annotations

import argparse
import asyncio
import base64
import io
import json
import os
import select
import signal
import socket
import statistics
import struct
import subprocess
import sys
import time
import urllib.request
import zipfile
from pathlib import Path

import numpy as np
from websockets.asyncio.client import connect
from websockets.exceptions import ConnectionClosed

ROOT = Path(__file__).resolve().parents[1]
GIB = 1024**3
MIB = 1024**2


# -- the server ------------------------------------------------------------------------------


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """``python -m app`` in a subprocess, with its log in a file."""

    def __init__(self, port: int, log: Path, server_path: Path | None, **env: str) -> None:
        self.port = port
        self.log = log
        environment = dict(os.environ, PORT=str(port), JETFIELD_LOG_LEVEL="warning", **env)
        if server_path is not None:
            environment["PYTHONPATH"] = str(server_path)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "app"],
            cwd=ROOT,
            env=environment,
            stdout=subprocess.DEVNULL,
            stderr=log.open("w"),
        )
        deadline = time.monotonic() + 120  # a first start may compile the numba kernels
        while time.monotonic() < deadline:
            try:
                with urllib.request.urlopen(self.url("/api/health"), timeout=1) as r:
                    if r.status == 200:
                        return
            except OSError:
                time.sleep(0.2)
        self.stop()
        raise RuntimeError(f"server did not start: {log.read_text()[-2000:]}")

    def url(self, path: str, scheme: str = "http") -> str:
        return f"{scheme}://127.0.0.1:{self.port}{path}"

    def _status(self, key: str) -> float:
        for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0
        raise RuntimeError(f"no {key} for pid {self.proc.pid}")

    def rss(self) -> float:
        """Resident memory now (MiB)."""
        return self._status("VmRSS")

    def reset_peak(self) -> float:
        """Start a new high-water mark at the present RSS; returns that RSS (MiB)."""
        Path(f"/proc/{self.proc.pid}/clear_refs").write_text("5")
        return self.rss()

    def peak(self) -> float:
        """Highest RSS since :meth:`reset_peak` (MiB)."""
        return self._status("VmHWM")

    def family(self) -> list[int]:
        """The server's process and its children (the session's heavy-work process)."""
        children = Path(f"/proc/{self.proc.pid}/task/{self.proc.pid}/children").read_text()
        return [self.proc.pid, *map(int, children.split())]

    def cpu_seconds(self) -> float:
        """User and system CPU time the server and its children used so far."""
        total = 0
        for pid in self.family():
            try:
                fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
            except FileNotFoundError:
                continue  # a child that has just ended
            total += int(fields[11]) + int(fields[12])
        return total / os.sysconf("SC_CLK_TCK")

    def wait_idle(self, share: float = 0.1, timeout: float = 60.0) -> None:
        """Until the server used less than ``share`` of a core over two half seconds running."""
        deadline, calm = time.monotonic() + timeout, 0
        while calm < 2 and time.monotonic() < deadline:
            before = self.cpu_seconds()
            time.sleep(0.5)
            calm = calm + 1 if self.cpu_seconds() - before < 0.5 * share else 0

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


# -- scenes ----------------------------------------------------------------------------------


def scene_2d(n: int, seed: int = 0, extent: float = 3.0) -> dict:
    rng = np.random.default_rng(seed)
    particles = [
        {
            "position": rng.uniform(-0.8 * extent, 0.8 * extent, 2).tolist(),
            "sigma": 0.6,
            "order": 0,
            "momentum": rng.normal(size=2).tolist(),
        }
        for _ in range(n)
    ]
    return {
        "schemaVersion": 1,
        "dim": 2,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-extent, -extent], "max": [extent, extent]},
        "particles": particles,
        "elements": [],
    }


def scene_3d(n: int = 200, seed: int = 1) -> dict:
    rng = np.random.default_rng(seed)
    particles = []
    for _ in range(n):
        mu = rng.normal(size=(3, 3))
        mu -= np.trace(mu) / 3 * np.eye(3)
        particles.append(
            {
                "position": rng.uniform(-2.5, 2.5, 3).tolist(),
                "sigma": 0.6,
                "order": 1,
                "momentum": rng.normal(size=3).tolist(),
                "mu": mu.tolist(),
            }
        )
    return {
        "schemaVersion": 1,
        "dim": 3,
        "kernel": {"a": 1.0},
        "bounds": {"min": [-3, -3, -3], "max": [3, 3, 3]},
        "particles": particles,
        "elements": [],
    }


def scene_text(revision: int, scene: dict, **settings) -> str:
    body = {"type": "scene", "revision": revision, "scene": scene}
    if settings:
        body["settings"] = settings
    return json.dumps(body, separators=(",", ":"))


# -- a WebSocket client that never reads -----------------------------------------------------


def raw_session(port: int, receive_buffer: int = 4096) -> socket.socket:
    """A WebSocket handshake on a plain socket with a small receive buffer; nothing is read after.

    The response headers are read a byte at a time, so no frame is taken off the socket.
    """
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, receive_buffer)
    s.connect(("127.0.0.1", port))
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall(
        (
            f"GET /api/session HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
        ).encode()
    )
    head = b""
    while not head.endswith(b"\r\n\r\n"):
        byte = s.recv(1)
        if not byte:
            raise RuntimeError(f"handshake refused: {head!r}")
        head += byte
    if b" 101 " not in head.split(b"\r\n", 1)[0]:
        raise RuntimeError(f"handshake refused: {head!r}")
    return s


def text_frame(text: str) -> bytes:
    """One masked text frame (a client's frames are masked)."""
    payload = text.encode()
    n = len(payload)
    if n < 126:
        head = struct.pack("!BB", 0x81, 0x80 | n)
    elif n < 2**16:
        head = struct.pack("!BBH", 0x81, 0x80 | 126, n)
    else:
        head = struct.pack("!BBQ", 0x81, 0x80 | 127, n)
    mask = os.urandom(4)
    body = (
        np.frombuffer(payload, np.uint8) ^ np.resize(np.frombuffer(mask, np.uint8), n)
    ).tobytes()
    return head + mask + body


def closed_by_peer(s: socket.socket) -> bool:
    """True once the server closed or reset the connection (peeks, never reads data)."""
    try:
        s.setblocking(False)
        try:
            s.send(b"")
            return False
        finally:
            s.setblocking(True)
    except OSError:
        return True


def stall(server: Server, seconds: float, rate: float) -> dict:
    scene = scene_3d()
    settings = {"maxLines": 300}
    before = server.reset_peak()
    s = raw_session(server.port)
    t0 = time.monotonic()
    sent, closed_at, every_10_s = 0, None, []
    while time.monotonic() - t0 < seconds:
        if time.monotonic() - t0 >= 10 * len(every_10_s):
            every_10_s.append(round(server.rss() - before, 1))
        scene["particles"][sent % len(scene["particles"])]["position"][0] += 0.01
        try:
            s.sendall(text_frame(scene_text(sent, scene, **settings)))
            sent += 1
        except OSError:
            closed_at = time.monotonic() - t0
            break
        time.sleep(max(0.0, t0 + sent / rate - time.monotonic()))
    end = server.rss()
    s.close()
    return {
        "revisions sent": sent,
        "closed by the server after (s)": None if closed_at is None else round(closed_at, 1),
        "RSS before (MiB)": round(before, 1),
        "RSS at the end (MiB)": round(end, 1),
        "peak RSS (MiB)": round(server.peak(), 1),
        "growth at the end (MiB)": round(end - before, 1),
        "growth every 10 s (MiB)": every_10_s,
        "peak growth (MiB)": round(server.peak() - before, 1),
    }


# -- uploads ---------------------------------------------------------------------------------


def stream_post(port: int, path: str, total: int, chunked: bool, chunk: int = MIB) -> dict:
    """POST ``total`` bytes, stopping as soon as the server answers; the answer and bytes sent."""
    s = socket.create_connection(("127.0.0.1", port))
    length = "Transfer-Encoding: chunked" if chunked else f"Content-Length: {total}"
    s.sendall(
        (
            f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
            f"Content-Type: application/octet-stream\r\n{length}\r\n\r\n"
        ).encode()
    )
    block = b"\x00" * chunk
    frame = f"{chunk:x}\r\n".encode() + block + b"\r\n" if chunked else block
    sent, answer = 0, b""
    try:
        while sent < total:
            readable, writable, _ = select.select([s], [s], [], 5.0)
            if readable:
                break
            if writable:
                s.sendall(frame)
                sent += chunk
        if sent >= total and chunked:
            s.sendall(b"0\r\n\r\n")
    except OSError:
        pass  # the server answered and closed while we were still sending
    s.settimeout(30)
    try:
        while b"\r\n\r\n" not in answer or len(answer) < answer.index(b"\r\n\r\n") + 4 + 10:
            data = s.recv(65536)
            if not data:
                break
            answer += data
    except OSError:
        pass
    s.close()
    head, _, body = answer.partition(b"\r\n\r\n")
    status = head.split(b" ", 2)[1].decode() if head else "no answer"
    answer_text = body[:300].decode(errors="replace")
    return {"status": status, "answer": answer_text, "sent (MiB)": sent / MIB}


def upload(server: Server) -> list[dict]:
    rows = []
    for chunked in (True, False):
        before = server.reset_peak()
        got = stream_post(server.port, "/api/fields?format=npz", GIB, chunked)
        rows.append(
            {
                "request": "chunked, no Content-Length" if chunked else "Content-Length: 1 GiB",
                **got,
                "peak RSS growth (MiB)": round(server.peak() - before, 1),
            }
        )
    return rows


# -- a decompression bomb ----------------------------------------------------------------------


def npz_bomb(n: int = 406) -> bytes:
    """An NPZ whose float32 velocity (n, n, n, 3) of zeros deflates ~1000:1."""
    out = io.BytesIO()
    header = {"descr": "<f4", "fortran_order": False, "shape": (n, n, n, 3)}
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        with z.open("velocity.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array_header_1_0(f, header)
            zeros = b"\x00" * (16 * MIB)
            left = n**3 * 3 * 4
            while left:
                f.write(zeros[: min(left, len(zeros))])
                left -= min(left, len(zeros))
        for key, value in (
            ("bounds_min", np.full(3, -1.0)),
            ("bounds_max", np.full(3, 1.0)),
            ("format_version", np.array(1)),
        ):
            buf = io.BytesIO()
            np.save(buf, value)
            z.writestr(f"{key}.npy", buf.getvalue())
    return out.getvalue()


def bomb(server: Server) -> dict:
    data = npz_bomb()
    before = server.reset_peak()
    request = urllib.request.Request(server.url("/api/fields?format=npz"), data=data, method="POST")
    t0 = time.perf_counter()
    try:
        with urllib.request.urlopen(request, timeout=300) as r:
            status, body = r.status, r.read()
    except urllib.error.HTTPError as exc:
        status, body = exc.code, exc.read()
    return {
        "file (MB)": round(len(data) / 1e6, 2),
        "velocity inflates to (MB)": round(406**3 * 3 * 4 / 1e6, 1),
        "status": status,
        "message": json.loads(body).get("detail", {}).get("message", body[:200].decode()),
        "answer time (s)": round(time.perf_counter() - t0, 2),
        "peak RSS growth (MiB)": round(server.peak() - before, 1),
    }


# -- another session's latency under a flood -------------------------------------------------


async def latencies(url: str, seconds: float) -> list[float]:
    """Send-to-done of a small 2D scene, one revision after another, for ``seconds``."""
    scene = scene_2d(16)
    out: list[float] = []
    async with connect(url, max_size=None) as ws:
        t_end = time.perf_counter() + seconds
        revision = 0
        while time.perf_counter() < t_end:
            scene["particles"][revision % 16]["position"][0] += 0.001
            t0 = time.perf_counter()
            await ws.send(scene_text(revision, scene, maxLines=40))
            while True:
                frame = await ws.recv()
                if isinstance(frame, bytes):
                    continue
                body = json.loads(frame)
                if body["type"] == "error":
                    raise RuntimeError(body)
                if body["type"] == "done" and body["revision"] == revision:
                    break
            out.append(1000 * (time.perf_counter() - t0))
            revision += 1
    return out


async def flooder(url: str, message_bytes: int, count_file: Path | None = None) -> None:
    """Send scene messages of ``message_bytes`` back to back; drain what comes back, writing
    the number of ``solve`` answers so far to ``count_file``."""
    n = 1
    while len(scene_text(0, scene_2d(n))) < message_bytes:
        n *= 2
    lo, hi = n // 2, n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if len(scene_text(0, scene_2d(mid))) < message_bytes else (lo, mid)
    body = scene_text(0, scene_2d(hi), maxLines=40)
    print(f"flooder: {hi} particles, {len(body)} bytes a message", flush=True)
    prefix, rest = body.split('"revision":0', 1)
    reader: asyncio.Task | None = None
    solved = 0
    while True:  # a pause (SIGSTOP) longer than the server's ping timeout ends a connection
        try:
            async with connect(url, max_size=None, ping_interval=None) as ws:

                async def drain(ws=ws) -> None:
                    nonlocal solved
                    async for message in ws:
                        if isinstance(message, str) and message.startswith('{"type": "solve"'):
                            solved += 1
                            if count_file is not None:
                                count_file.write_text(str(solved))

                reader = asyncio.create_task(drain())
                revision = 0
                while True:
                    await ws.send(f'{prefix}"revision":{revision}{rest}')
                    revision += 1
        except (ConnectionClosed, OSError):
            if reader is not None:
                reader.cancel()
            print("flooder: the server closed the connection; again", file=sys.stderr, flush=True)


def flood(server: Server, seconds: float, message_bytes: int, rounds: int) -> dict:
    """Quiet and flooded phases in turns (the flooder paused with SIGSTOP between), so that both
    see the same background load: ``rounds`` pairs of ``seconds`` each."""
    url = server.url("/api/session", "ws")
    asyncio.run(latencies(url, 1.0))  # the first revisions wait for the kernels' compilation
    count_file = server.log.with_suffix(".flooder-solves")
    count_file.write_text("0")
    child = subprocess.Popen(
        [sys.executable, __file__, "--flooder", url, "--message-bytes", str(message_bytes)]
        + ["--count-file", str(count_file)]
    )
    flooder_solves = 0
    quiet: list[float] = []
    flooded: list[float] = []
    ratios: list[float] = []
    try:
        time.sleep(3.0)  # the flooder is connected and sending
        for _ in range(rounds):
            child.send_signal(signal.SIGSTOP)
            server.wait_idle()  # the server ends the work already received
            calm = asyncio.run(latencies(url, seconds))
            child.send_signal(signal.SIGCONT)
            time.sleep(2.0)  # the flood is under way again
            before = int(count_file.read_text() or 0)
            busy = asyncio.run(latencies(url, seconds))
            flooder_solves += int(count_file.read_text() or 0) - before
            quiet += calm
            flooded += busy
            ratios.append(statistics.median(busy) / statistics.median(calm))
    finally:
        child.send_signal(signal.SIGCONT)
        child.terminate()
        child.wait()
    quiet_ms, flooded_ms = statistics.median(quiet), statistics.median(flooded)
    return {
        "quiet: revisions, median, p95 (ms)": (len(quiet), round(quiet_ms, 1), p95(quiet)),
        "flooded: revisions, median, p95 (ms)": (len(flooded), round(flooded_ms, 1), p95(flooded)),
        "median ratio": round(flooded_ms / quiet_ms, 2),
        "ratio of each round's medians": [round(r, 2) for r in ratios],
        "flooder's revisions solved during the flooded phases": flooder_solves,
    }


def p95(values: list[float]) -> float:
    return round(float(np.percentile(values, 95)), 1)


# -- main --------------------------------------------------------------------------------------


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--part", choices=("stall", "upload", "bomb", "flood"), action="append")
    parser.add_argument("--stall-seconds", type=float, default=60.0)
    parser.add_argument("--stall-rate", type=float, default=10.0, help="revisions a second")
    parser.add_argument("--flood-seconds", type=float, default=4.0, help="each phase")
    parser.add_argument("--flood-rounds", type=int, default=8)
    parser.add_argument("--message-bytes", type=int, default=1_700_000)
    parser.add_argument("--server-path", type=Path, help="a checkout's backend/ to run instead")
    parser.add_argument("--log-dir", type=Path, default=Path("/tmp"))
    parser.add_argument("--flooder", metavar="URL", help=argparse.SUPPRESS)
    parser.add_argument("--count-file", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.flooder:
        asyncio.run(flooder(args.flooder, args.message_bytes, args.count_file))
        return
    parts = args.part or ["stall", "upload", "bomb", "flood"]
    print(f"# bench/security_resources.py {' '.join(sys.argv[1:])}")
    print(
        f"started {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}, "
        f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores"
    )
    if args.server_path:
        print(f"server from {args.server_path}")

    def run(name: str, **env: str):
        server = Server(free_port(), args.log_dir / f"security-{name}.log", args.server_path, **env)
        return server

    for part in parts:
        print(f"\n## {part}")
        if part == "stall":
            for label, timeout in (("timeout longer than the run", "600"), ("default timeout", "")):
                env = {"JETFIELD_SESSION_SEND_TIMEOUT_S": timeout} if timeout else {}
                server = run(f"stall-{timeout or 'default'}", **env)
                try:
                    print(label, json.dumps(stall(server, args.stall_seconds, args.stall_rate)))
                finally:
                    server.stop()
                closes = [line for line in server.log.read_text().splitlines() if "session" in line]
                print("  server log:", closes[-3:])
        else:
            # the paused flooder reads nothing for a while: it must not be closed as stalled
            env = {"JETFIELD_SESSION_SEND_TIMEOUT_S": "600"} if part == "flood" else {}
            server = run(part, **env)
            try:
                if part == "upload":
                    for row in upload(server):
                        print(json.dumps(row))
                elif part == "bomb":
                    print(json.dumps(bomb(server)))
                else:
                    got = flood(server, args.flood_seconds, args.message_bytes, args.flood_rounds)
                    print(json.dumps(got))
            finally:
                server.stop()
    print(
        f"\nended {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}, "
        f"load average {os.getloadavg()[0]:.2f}"
    )


if __name__ == "__main__":
    main()
