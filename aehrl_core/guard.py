"""Processes that die with the process that started them, however it ends (SIGKILL included).

``start_guard()`` starts a small watcher in its own session. It follows every process its parent
starts from then on (children, and their children: Ray's head processes, agents and workers, an
MLflow server and its workers), and when the parent ends, even by SIGKILL, it stops them: SIGTERM,
then SIGKILL after a grace period; those named with ``stop_last`` (a tracking server) after the
others, so that stopped cells can still log to it. It learns of the end from its stdin, a pipe only the parent
holds: the pipe closes when the parent dies. Linux (``/proc``) only; elsewhere nothing is guarded.
Ray's own clean-up is not enough on its own: its agents outlive a SIGKILLed driver for minutes.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path


def start_guard() -> subprocess.Popen | None:
    """A small process, in its own session, that kills every process the driver starts from now on
    (Ray's, the tracking server, their children) once the driver ends, however it ends."""
    if not Path("/proc").is_dir():
        return None
    children = [str(pid) for pid, (ppid, _, _) in _processes().items() if ppid == os.getpid()]
    return subprocess.Popen([sys.executable, "-m", "aehrl_core.guard", str(os.getpid()), *children],
                            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)


def stop_last(guard: subprocess.Popen | None, pid: int) -> None:
    """Stop ``pid`` (and its children) only after everything else: a tracking server outlives the
    cells that flush their last metrics to it when they are stopped."""
    if guard is not None:
        guard.stdin.write(f"last {pid}\n".encode())
        guard.stdin.flush()


def stop_guard(guard: subprocess.Popen | None) -> None:
    if guard is None:
        return
    guard.stdin.close()  # the guard's signal: clean up, the driver is ending
    try:
        guard.wait(timeout=30)
    except subprocess.TimeoutExpired:
        guard.kill()


def _processes() -> dict[int, tuple[int, int, str]]:
    """``pid -> (parent pid, start time, state)`` from /proc."""
    table = {}
    for entry in os.scandir("/proc"):
        if entry.name.isdigit():
            try:
                with open(f"/proc/{entry.name}/stat", encoding="ascii", errors="replace") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            table[int(entry.name)] = (int(fields[1]), int(fields[19]), fields[0])
    return table


def _guard(driver: int, ignore: set[int]) -> None:
    import select

    tracked: dict[int, tuple[int, int]] = {}  # pid -> (start time: a recycled pid is not ours, parent)
    last: set[int] = set()
    buffer = b""

    def scan() -> None:
        table = _processes()
        children: dict[int, list[int]] = {}
        for pid, (ppid, _, _) in table.items():
            children.setdefault(ppid, []).append(pid)
        todo = [p for p in children.get(driver, []) if p not in ignore and p != os.getpid()] + list(tracked)
        while todo:
            pid = todo.pop()
            if pid in table and tracked.setdefault(pid, table[pid][1::-1])[0] == table[pid][1]:
                todo.extend(p for p in children.get(pid, []) if p not in tracked)

    def in_last(pid: int) -> bool:
        seen = set()
        while pid in tracked and pid not in seen:
            if pid in last:
                return True
            seen.add(pid)
            pid = tracked[pid][1]
        return False

    while True:
        scan()
        ready, _, _ = select.select([0], [], [], 0.5)
        if ready:
            data = os.read(0, 4096)
            if not data:
                break
            buffer += data
            *lines, buffer = buffer.split(b"\n")
            last.update(int(line.split()[1]) for line in lines if line.startswith(b"last "))
    scan()
    _stop([p for p in tracked if not in_last(p)], tracked)
    _stop([p for p in tracked if in_last(p)], tracked)


def _stop(pids: list[int], tracked: dict[int, tuple[int, int]], grace: float = 10.0) -> None:
    """SIGTERM, then SIGKILL what is still running after ``grace`` seconds."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        table = _processes()
        alive = [p for p in pids if p in table and table[p][1] == tracked[p][0] and table[p][2] != "Z"]
        for pid in alive:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.time() + (grace if sig == signal.SIGTERM else 0)
        while alive and time.time() < deadline:
            time.sleep(0.2)
            table = _processes()
            alive = [p for p in alive if p in table and table[p][1] == tracked[p][0] and table[p][2] != "Z"]
        if not alive:
            return


if __name__ == "__main__":
    _guard(int(sys.argv[1]), {int(p) for p in sys.argv[2:]})
