"""Processes that die with the process that started them, however it ends (SIGKILL included).

``start_guard()`` starts a small watcher in its own session. It follows every process its parent
starts from then on (children, and their children: Ray's head processes, agents and workers, an
MLflow server and its workers), and when the parent ends, even by SIGKILL, it stops them: SIGTERM,
then SIGKILL after a grace period; those named with ``stop_last`` (a tracking server) after the
others, so that stopped cells can still log to it. It learns of the end from its stdin, a pipe only the parent
holds: the pipe closes when the parent dies. The process table is psutil's (a ``psutil.Process`` is a pid
and its creation time, so a recycled pid is not taken for ours); POSIX only (``select`` on a pipe, sessions),
elsewhere nothing is guarded. Ray's own clean-up is not enough on its own: its agents outlive a SIGKILLed
driver for minutes.
"""

from __future__ import annotations

import os
import select
import subprocess
import sys
import time

import psutil


def start_guard() -> subprocess.Popen | None:
    """A small process, in its own session, that kills every process the driver starts from now on
    (Ray's, the tracking server, their children) once the driver ends, however it ends."""
    if os.name != "posix":
        return None
    children = [str(child.pid) for child in psutil.Process().children()]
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


def _guard(driver: int, ignore: set[int]) -> None:
    tracked: dict[int, tuple[psutil.Process, int]] = {}  # pid -> (the process, its first parent)
    last: set[int] = set()
    buffer = b""

    def scan() -> None:
        table, children = {}, {}
        for proc in psutil.process_iter(["ppid"]):
            table[proc.pid] = proc
            children.setdefault(proc.info["ppid"], []).append(proc.pid)
        todo = [p for p in children.get(driver, []) if p not in ignore and p != os.getpid()] + list(tracked)
        while todo:
            pid = todo.pop()
            if pid in table and tracked.setdefault(pid, (table[pid], table[pid].info["ppid"]))[0] == table[pid]:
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
    _stop([proc for pid, (proc, _) in tracked.items() if not in_last(pid)])
    _stop([proc for pid, (proc, _) in tracked.items() if in_last(pid)])


def _stop(procs: list[psutil.Process], grace: float = 10.0) -> None:
    """SIGTERM, then SIGKILL what is still running after ``grace`` seconds."""
    alive = running(procs)
    for stop, wait in ((psutil.Process.terminate, grace), (psutil.Process.kill, 0.0)):
        for proc in alive:
            try:
                stop(proc)  # psutil checks the creation time first: a recycled pid is left alone
            except psutil.Error:
                pass
        deadline = time.monotonic() + wait
        while alive and time.monotonic() < deadline:
            time.sleep(0.2)
            alive = running(alive)
        if not (alive := running(alive)):
            return


def running(procs: list[psutil.Process]) -> list[psutil.Process]:
    """Those still running: not ended, not a zombie waiting for its parent, not a recycled pid."""
    out = []
    for proc in procs:
        try:
            if proc.is_running() and proc.status() != psutil.STATUS_ZOMBIE:
                out.append(proc)
        except psutil.Error:
            pass
    return out


if __name__ == "__main__":
    _guard(int(sys.argv[1]), {int(p) for p in sys.argv[2:]})
