"""The stderr notice of a kernel compile: a first run that explains itself.

numba compiles a robot's kernels the first time they run on a machine (and
after an upgrade of ampt or numba), then loads them from its disk cache.
The compile takes tens of seconds; without a word it looks like a hang.
:class:`CompileNotice` is the ``notice`` of ``tracker.warmup.load_kernels``:
one line when the compile starts (with a rich spinner on a terminal, a plain
line otherwise, e.g. in CI), one when it ends, with where the kernels were
cached.  A warm cache prints nothing.
"""

from __future__ import annotations

import sys

__all__ = ["CompileNotice"]


def _versions() -> str:
    import numba

    from ampt_cli import __version__

    return f"ampt {__version__}, numba {numba.__version__}"


class CompileNotice:
    """Tells the user on stderr that a robot's kernels are being compiled, once per machine and version."""

    def __init__(self, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self._status = None

    def start(self, robot: str, estimate_s: float) -> None:
        line = (f"compiling the {robot}'s kernels: once for this machine ({_versions()}), "
                f"about {estimate_s:.0f} s")
        from rich.console import Console

        console = Console(file=self.stream)
        if console.is_terminal:
            self._status = console.status(line + " ...", spinner="dots")
            self._status.start()
        else:
            print(line + " ...", file=self.stream, flush=True)

    def stop(self, robot: str, seconds: float, where: str, ok: bool) -> None:
        if self._status is not None:
            self._status.stop()
            self._status = None
        if ok:
            print(f"compiled the {robot}'s kernels in {seconds:.1f} s, cached in {where} "
                  "(later runs load them in about a second)", file=self.stream, flush=True)
        else:
            print(f"compiling the {robot}'s kernels failed after {seconds:.1f} s", file=self.stream, flush=True)
