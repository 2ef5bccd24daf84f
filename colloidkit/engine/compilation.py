"""Time spent compiling numba kernels, kept apart from the run time.

numba compiles a kernel at its first call for each argument type, or loads it from its on-disk
cache; only a real compilation fires the event ``numba:compile`` (a cache load does not). One
process-wide listener (``install``) adds up the outermost compilations (a kernel compiling the
kernels it calls counts once) and says on stderr, once per process, that compilation is
happening: a run after an install or a change of a kernel is otherwise silent for ~1 minute.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

from numba.core import event

#: The stderr line printed at the first compilation of a process.
NOTICE = ("colloidkit: compiling numba kernels (once after an install or a change of a kernel; "
          "cached on disk for later runs) ...")


class CompileListener(event.Listener):
    """Seconds in outermost ``numba:compile`` events, and the kernels compiled (outside numba's
    own implementations of numpy and builtins) in the order their compilation started."""

    def __init__(self, stream: TextIO | None = None) -> None:
        """``stream`` receives ``NOTICE`` at the first compilation (stderr when None)."""
        self.seconds = 0.0
        self.kernels: list[str] = []
        self._stream = stream
        self._depth = 0
        self._started = 0.0
        self._announced = False

    def on_start(self, ev: event.Event) -> None:
        if self._depth == 0:
            self._started = time.perf_counter()
            if not self._announced:
                self._announced = True
                print(NOTICE, file=self._stream or sys.stderr, flush=True)
        self._depth += 1
        data = ev.data if isinstance(ev.data, dict) else {}
        func = getattr(data.get("dispatcher"), "py_func", None)
        if func is not None and not func.__module__.startswith("numba."):
            self.kernels.append(f"{func.__module__}.{func.__qualname__}")

    def on_end(self, ev: event.Event) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._started


_LISTENER: CompileListener | None = None


def install() -> CompileListener:
    """The process-wide listener, registered with numba at the first call."""
    global _LISTENER
    if _LISTENER is None:
        _LISTENER = CompileListener()
        event.register("numba:compile", _LISTENER)
    return _LISTENER


class RunClock:
    """Wall time since construction, in seconds, with numba compilation taken out."""

    def __init__(self) -> None:
        self._listener = install()
        self._compile0 = self._listener.seconds
        self._t0 = time.perf_counter()

    def compile_time(self) -> float:
        """Seconds of numba compilation since construction."""
        return self._listener.seconds - self._compile0

    def elapsed(self) -> float:
        """Seconds since construction, compilation excluded."""
        return time.perf_counter() - self._t0 - self.compile_time()
