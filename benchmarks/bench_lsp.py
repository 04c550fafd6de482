"""Language server latency and memory: time from a `didChange` to its `publishDiagnostics` on 200-, 2,000-
and 20,000-line files (goal: under 100 ms at 2,000 lines), and the server's resident memory.

The server is started as editors start it (`python -m mgc lsp`, stdio) and driven by a minimal JSON-RPC
client: open a generated domain, then alternately break and repair one line with incremental changes and
time each change until the diagnostics of that version arrive (the debounce, `DEBOUNCE_SECONDS`, included).
For comparison, the time of `dsl.check_source` alone on the same text in this process.

    .venv/bin/python benchmarks/bench_lsp.py [--sizes 200,2000,20000] [--repeat 7]
"""
from __future__ import annotations

import argparse
import json
import os
import queue
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def domain_text(lines: int) -> str:
    """A valid domain of about `lines` lines: objects, predicates, operators, tasks, methods, lexicon."""
    head = ["domain bench", "types object, block < object, location", "categories S, NP", "lexicon",
            '  "it" : NP := it']
    body: list[str] = []
    i = 0
    while len(head) + len(body) < lines:
        body += [f"objects b{i}: block",
                 f"predicates p{i}(o: object), q{i}(o: object)",
                 f"operator OP{i}(o: object)",
                 f"  pre p{i}(o), not q{i}(o)",
                 f"  add q{i}(o)",
                 f"task t{i}(o: object)",
                 f"method m{i} = t{i}(o):",
                 f"  a: OP{i}(o), b: OP{i}(o)",
                 "  order a < b",
                 f"init p{i}(b{i})"]
        i += 1
    return "\n".join((head + body)[:lines]) + "\n"


class Client:
    """Just enough LSP over the server's stdin/stdout."""

    def __init__(self) -> None:
        self.proc = subprocess.Popen([sys.executable, "-m", "mgc", "lsp"], cwd=ROOT, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
        self.inbox: queue.Queue = queue.Queue()
        self.next_id = 0
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        out = self.proc.stdout
        while True:
            length = None
            while True:
                line = out.readline()
                if not line:
                    return
                if line in (b"\r\n", b"\n"):
                    break
                if line.lower().startswith(b"content-length:"):
                    length = int(line.split(b":")[1])
            self.inbox.put((time.perf_counter(), json.loads(out.read(length))))

    def send(self, method: str, params, request: bool = False):
        msg = {"jsonrpc": "2.0", "method": method, "params": params}
        if request:
            self.next_id += 1
            msg["id"] = self.next_id
        data = json.dumps(msg).encode()
        self.proc.stdin.write(b"Content-Length: %d\r\n\r\n" % len(data) + data)
        self.proc.stdin.flush()
        return msg.get("id")

    def wait(self, pred, timeout: float = 120.0):
        end = time.perf_counter() + timeout
        while True:
            at, msg = self.inbox.get(timeout=max(0.01, end - time.perf_counter()))
            if pred(msg):
                return at, msg

    def memory_kib(self) -> tuple[int, int]:
        """(VmRSS, VmHWM) of the server process, KiB."""
        fields = {}
        for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
            key, _, value = line.partition(":")
            fields[key] = value.strip()
        return int(fields["VmRSS"].split()[0]), int(fields["VmHWM"].split()[0])

    def cpu_seconds(self) -> float:
        """User + system CPU time the server process has used."""
        fields = Path(f"/proc/{self.proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def close(self) -> None:
        rid = self.send("shutdown", None, request=True)
        self.wait(lambda m: m.get("id") == rid, 30)
        self.send("exit", None)
        self.proc.wait(30)


def bench(sizes: list[int], repeat: int) -> list[dict]:
    from dsl.frontend.loader import check_source
    client = Client()
    rid = client.send("initialize", {"processId": os.getpid(), "rootUri": None, "capabilities": {}}, request=True)
    client.wait(lambda m: m.get("id") == rid)
    client.send("initialized", {})
    rows = []
    for n in sizes:
        text = domain_text(n)
        uri = f"file:///bench/bench_{n}.mg"
        client.send("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "mg", "version": 1,
                                                              "text": text}})
        client.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics" and
                    m["params"]["uri"] == uri and m["params"].get("version") == 1)
        all_lines = text.split("\n")
        line = next(i for i in range(n // 2, n) if all_lines[i].startswith("init"))  # breaking it hides nothing
        current = all_lines[line]
        times = []
        cpu0 = client.cpu_seconds()
        for k in range(repeat * 2):
            version = k + 2
            new = current + " $" if k % 2 == 0 else current  # break the line, then repair it
            old_len = len(current) + (2 if k % 2 == 1 else 0)
            t0 = time.perf_counter()
            client.send("textDocument/didChange", {
                "textDocument": {"uri": uri, "version": version},
                "contentChanges": [{"range": {"start": {"line": line, "character": 0},
                                              "end": {"line": line, "character": old_len}}, "text": new}]})
            at, msg = client.wait(lambda m: m.get("method") == "textDocument/publishDiagnostics" and
                                  m["params"]["uri"] == uri and m["params"].get("version") == version)
            expected = 1 if k % 2 == 0 else 0
            assert len(msg["params"]["diagnostics"]) == expected, msg["params"]["diagnostics"][:2]
            times.append(at - t0)
        cpu = (client.cpu_seconds() - cpu0) / len(times)
        check = float("inf")
        for _ in range(3):  # the best of three: the first builds the parser
            t0 = time.perf_counter()
            check_source(text, "bench.mg")
            check = min(check, time.perf_counter() - t0)
        rss, hwm = client.memory_kib()
        rows.append({"lines": n, "median_ms": 1000 * statistics.median(times), "max_ms": 1000 * max(times), "cpu_ms": 1000 * cpu,
                     "check_ms": 1000 * check, "rss_mib": rss / 1024, "peak_mib": hwm / 1024})
        client.send("textDocument/didClose", {"textDocument": {"uri": uri}})
    client.close()
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", default="200,2000,20000")
    p.add_argument("--repeat", type=int, default=7)
    args = p.parse_args()
    rows = bench([int(s) for s in args.sizes.split(",")], args.repeat)
    print("| lines | didChange → diagnostics, median | max | server CPU per change | check_source alone (wall) "
          "| server RSS | peak RSS |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        print(f"| {r['lines']:,} | {r['median_ms']:.0f} ms | {r['max_ms']:.0f} ms | {r['cpu_ms']:.0f} ms | "
              f"{r['check_ms']:.0f} ms | "
              f"{r['rss_mib']:.0f} MiB | {r['peak_mib']:.0f} MiB |")


if __name__ == "__main__":
    main()
