"""The typer application object, global options and error handling."""

from __future__ import annotations

import errno
import os
import sys
from typing import Any, NoReturn

import typer
from rich.console import Console
from typer.core import TyperGroup

try:  # typer 0.2x vendors its own click as typer._click; older ones use click itself
    from typer._click import exceptions as _click_errors
except ImportError:  # pragma: no cover - depends on the installed typer
    from click import exceptions as _click_errors

from ampt_cli import __version__
from ampt_cli.cli.options import EXIT_USER_ERROR, STATE, print_warnings

__all__ = ["app", "OneLineErrors", "usage_line", "EXIT_BROKEN_PIPE"]

EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, what a shell reports for `cmd | head -1`


def usage_line(exc: Exception) -> str:
    """One line for a command-line usage error: the command, click's message, where to look.

    ``ampt track: Missing argument 'LOG'. (see ampt track --help)``
    """
    ctx = getattr(exc, "ctx", None)
    where = f"{ctx.command_path}: " if ctx is not None else ""
    see = f" (see {ctx.command_path} --help)" if ctx is not None else ""
    return f"error: {where}{' '.join(exc.format_message().split())}{see}"


def _closed_pipes() -> list[int]:
    """The standard streams (1, 2) that are pipes or sockets whose reader has gone.

    A pipe with no reader polls as POLLERR on its write end (POLLHUP for a
    socket); where ``poll`` is missing, both are assumed closed.
    """
    import select

    if not hasattr(select, "poll"):
        return [1, 2]
    closed = []
    for fd in (1, 2):
        poller = select.poll()
        poller.register(fd, select.POLLOUT)
        try:
            events = poller.poll(0)
        except OSError:
            continue
        if any(ev & (select.POLLERR | select.POLLHUP) for _, ev in events):
            closed.append(fd)
    return closed


def quiet_broken_pipe(exc: BaseException) -> NoReturn:
    """Exit 141 without a word when stdout (or stderr) was closed by its reader (``ampt sweep ... | head -1``).

    Python ignores SIGPIPE, so a write to a closed pipe raises
    ``BrokenPipeError``; click would turn it into exit 1 (batch's mismatch
    status) and rich into ``SystemExit(1)``.  Devnull is put under the
    closed stream so the flush at interpreter exit cannot fail again.  A
    broken pipe that is not one of the standard streams (a worker's
    connection) is not the reader's doing: it is raised on.
    """
    closed = _closed_pipes()
    if not closed or getattr(exc, "errno", errno.EPIPE) != errno.EPIPE:
        raise exc
    devnull = os.open(os.devnull, os.O_WRONLY)
    for fd in closed:
        os.dup2(devnull, fd)
    os.close(devnull)
    sys.exit(EXIT_BROKEN_PIPE)


def _rich_broken_pipe(self: Any) -> NoReturn:
    """``rich.console.Console.on_broken_pipe``: our exit status instead of rich's ``SystemExit(1)``."""
    self.quiet = True
    quiet_broken_pipe(BrokenPipeError(errno.EPIPE, os.strerror(errno.EPIPE)))


class OneLineErrors(TyperGroup):
    """The root command, whose usage errors are one stderr line and exit 2.

    Typer prints click's usage errors (missing argument, unknown option, bad
    type) as a multi-line rich box; the house rule is one line for every bad
    input, as :func:`~ampt_cli.cli.options.cli_errors` does for ours.  Click
    is run in non-standalone mode so its exceptions reach this method.  A
    broken pipe on stdout is exit 141, silently (:func:`quiet_broken_pipe`),
    caught before click's own handler (exit 1) in both phases where output
    is written: parsing (``--help``, ``--version``) and the verb.
    """

    def make_context(self, *args: Any, **kwargs: Any) -> Any:
        try:
            return super().make_context(*args, **kwargs)
        except BrokenPipeError as exc:
            quiet_broken_pipe(exc)

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except BrokenPipeError as exc:
            quiet_broken_pipe(exc)

    def main(self, args: Any = None, prog_name: Any = None, complete_var: Any = None,
             standalone_mode: bool = True, **extra: Any) -> Any:
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _click_errors.ClickException as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":  # typer has printed the help already
                sys.exit(exc.exit_code)
            typer.echo(usage_line(exc), err=True)
            sys.exit(EXIT_USER_ERROR if isinstance(exc, _click_errors.UsageError) else exc.exit_code)
        except typer.Abort:
            typer.echo("aborted", err=True)
            sys.exit(1)
        sys.exit(code if isinstance(code, int) else 0)


Console.on_broken_pipe = _rich_broken_pipe  # type: ignore[method-assign]  # every Console of the verbs

app = typer.Typer(
    cls=OneLineErrors,
    name="ampt",
    help="Certify the pose and assembly mode of a parallel robot from its encoder and torque logs.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"ampt {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", "-V", callback=_version, is_eager=True, help="Show the version and exit."),
    debug: bool = typer.Option(False, "--debug", help="Show the full traceback of an error instead of one line."),
) -> None:
    """Certify the pose and assembly mode of a parallel robot from its logs."""
    STATE.debug = debug
    print_warnings()
    # Overflow to inf and NaN (empty) are expected values of the interval
    # core, not events worth a warning on the user's terminal.
    import numpy as np

    np.seterr(all="ignore")
