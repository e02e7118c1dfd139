"""The process guard: what a driver starts dies with it, even by SIGKILL; ``stop_last`` ones after the others."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import psutil
import pytest

from aehrl_core.guard import running

#: on SIGTERM, append NAME to LOG and exit; otherwise sleep
SLEEPER = ("import signal, sys, time\n"
           "def stop(*_):\n"
           "    open(sys.argv[2], 'a').write(sys.argv[1] + '\\n'); sys.exit(0)\n"
           "signal.signal(signal.SIGTERM, stop)\n"
           "if sys.argv[3:]: __import__('subprocess').Popen([sys.executable, '-c', sys.argv[3], 'grandchild', sys.argv[2]])\n"
           "if sys.argv[1] == 'grandchild': open(sys.argv[2] + '.grandchild', 'w').write('up')\n"
           "time.sleep(600)\n")

#: a driver: one child before the guard (not its to stop), then a worker with a grandchild and a "server";
#: "ready" once the guard has read two lines from its pipe (FIONREAD: none left unread), so it has scanned
#: the process table at least once after the grandchild existed (it reads between scans)
DRIVER = ("import fcntl, struct, subprocess, sys, termios, time\n"
          "from aehrl_core.guard import start_guard, stop_last\n"
          "sleeper, log = sys.argv[1], sys.argv[2]\n"
          "before = subprocess.Popen([sys.executable, '-c', sleeper, 'before', log])\n"
          "guard = start_guard()\n"
          "subprocess.Popen([sys.executable, '-c', sleeper, 'worker', log, sleeper])\n"
          "server = subprocess.Popen([sys.executable, '-c', sleeper, 'server', log])\n"
          "while not open(log + '.grandchild', 'a').tell(): time.sleep(0.05)\n"
          "def read(line):\n"
          "    guard.stdin.write(line); guard.stdin.flush()\n"
          "    while struct.unpack('i', fcntl.ioctl(guard.stdin.fileno(), termios.FIONREAD, b'    '))[0]:\n"
          "        time.sleep(0.05)\n"
          "stop_last(guard, server.pid)\n"
          "read(b'')\n"
          "read(b'scanned?\\n')\n"
          "print('ready', flush=True)\n"
          "time.sleep(600)\n")


def _wait_for(predicate, timeout: float):
    deadline = time.monotonic() + timeout
    while not (value := predicate()) and time.monotonic() < deadline:
        time.sleep(0.1)
    return value


@pytest.mark.skipif(os.name != "posix", reason="the guard is POSIX only")
def test_sigkilled_driver_takes_what_it_started_with_it_and_the_server_last(tmp_path):
    log = tmp_path / "stopped.log"
    driver = subprocess.Popen([sys.executable, "-c", DRIVER, SLEEPER, str(log)], stdout=subprocess.PIPE, text=True)
    everything: list[psutil.Process] = []
    try:
        assert driver.stdout.readline() == "ready\n"
        everything = psutil.Process(driver.pid).children(recursive=True)
        assert len(running(everything)) == 5  # the guard, before, the worker, its grandchild, the server
        before = next(p for p in everything if p.cmdline()[-2:] == ["before", str(log)])
        driver.send_signal(signal.SIGKILL)
        driver.wait(timeout=30)
        gone = [p for p in everything if p != before]
        assert _wait_for(lambda: not running(gone), timeout=30), [p.cmdline() for p in running(gone)]
        assert running([before]) == [before]  # started before the guard: not the guard's
        stopped = log.read_text().split()
        assert sorted(stopped) == ["grandchild", "server", "worker"] and stopped[-1] == "server", stopped
    finally:
        for proc in running(everything):
            proc.kill()
        if driver.poll() is None:
            driver.kill()
            driver.wait()
