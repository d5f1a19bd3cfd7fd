"""The realizability check on save, in a child process.

A thread would not do: the BDD library's long calls may hold the interpreter
lock (freezing the server while the solver runs), a thread cannot be stopped
when a newer edit makes its answer useless, and a solver that exhausts memory
would take the server with it. A child process has none of these problems.

The child must not outlive the server (killed by SIGTERM or SIGKILL, it cannot
clean up): on Linux the kernel sends the child SIGKILL when the server dies
(``PR_SET_PDEATHSIG``), and everywhere a watchdog thread in the child ends it
once its parent is gone.
"""

from __future__ import annotations

import asyncio
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from multiprocessing.connection import Connection

from semplan.errors import Diagnostic
from semplan.logic.gr1 import GR1Spec
from semplan.lsp import analysis

#: a fresh interpreter, not a fork of a process with threads
_CONTEXT = multiprocessing.get_context("spawn")


#: seconds between the watchdog's looks at the parent
PARENT_POLL = 0.5
#: from <linux/prctl.h>
_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int) -> None:
    """End this process when process ``parent`` ends: the kernel's death signal where there is one,
    and a watchdog thread that polls the parent's pid (for other systems, and as a second guard)."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass  # no prctl in this libc: the watchdog alone
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL)
        os._exit(1)

    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def _check(sender: Connection, spec: GR1Spec, filename: str, semantics: str, parent: int) -> None:
    die_with_parent(parent)
    # stdout is the editor's JSON-RPC channel, inherited from the server: anything printed here,
    # by Python or by the BDD library, goes to stderr instead
    sys.stdout.flush()
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    sys.stdout = sys.stderr
    try:
        sender.send(("ok", analysis.realizability_diagnostics(spec, filename, semantics)))
    except Exception as exc:  # reported to the server's log; the editor keeps the compile diagnostics
        sender.send(("failed", f"{type(exc).__name__}: {exc}"))
    finally:
        sender.close()


def _receive(receiver: Connection) -> tuple[str, object] | None:
    """The child's answer; None when it was stopped before answering."""
    try:
        return receiver.recv()
    except EOFError:
        return None
    finally:
        receiver.close()


class RealizabilityChecks:
    """At most one check per document; starting a new one stops the old."""

    def __init__(self) -> None:
        self.running: dict[str, multiprocessing.Process] = {}

    async def run(self, key: str, spec: GR1Spec, filename: str, semantics: str) -> list[Diagnostic] | None:
        """The diagnostics of the check, or None when it was stopped or failed (the failure is raised)."""
        self.stop(key)
        receiver, sender = _CONTEXT.Pipe(duplex=False)
        process = _CONTEXT.Process(target=_check, args=(sender, spec, filename, semantics, os.getpid()), daemon=True)
        process.start()
        sender.close()  # the child holds the only writer now, so its end is our EOF
        self.running[key] = process
        try:
            answer = await asyncio.get_running_loop().run_in_executor(None, _receive, receiver)
        finally:
            if self.running.get(key) is process:
                del self.running[key]
            process.join(timeout=10)
        if answer is None:
            return None
        status, payload = answer
        if status != "ok":
            raise RuntimeError(f"realizability check of {filename} failed: {payload}")
        return payload

    def stop(self, key: str) -> None:
        process = self.running.pop(key, None)
        if process is not None:
            process.terminate()

    def stop_all(self) -> None:
        for key in list(self.running):
            self.stop(key)
