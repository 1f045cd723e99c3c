"""Behaviour shared by every ``limbtrack`` sub-command: output checks, error messages, interrupts.

Light on purpose (standard library only), so that ``limbtrack --help`` imports nothing heavy.
A command module uses it like this::

    from ..cli_io import check_output_file, write_atomic

    def register(subparsers):
        subparsers.add_parser("mycommand", help="...", arguments=add_arguments)   # options added on first use

    def add_arguments(parser):
        from ..heavy_module import NAMES          # heavy imports inside functions only
        parser.add_argument("--out", type=Path, required=True)
        parser.set_defaults(func=run)

    def run(args):
        out = check_output_file(args.out, inputs=[args.input], suffix=".csv")   # before any work
        ...                                       # raise ValueError("what is wrong; the fix") for bad input
        write_atomic(out, lambda tmp: frame.to_csv(tmp, index=False))
        return 0

The rules every command follows:

- **Output before work.** ``check_output_file`` / ``check_output_folder`` run before anything is
  computed. One folder rule everywhere: a missing output folder is created (with its parents);
  a path that cannot be written, an output that is a folder where a file is wanted (or a file
  where a folder is wanted), and an output that is one of the inputs are refused, naming the
  option and the fix. Inputs are never written.
- **User errors are one line.** ``ValueError``, ``KeyError`` and ``OSError`` (a missing file, a
  read-only file system, a permission) raised by a command are printed by ``report_error`` as
  ``limbtrack COMMAND: error: MESSAGE`` (exit 2), with plain numbers (never ``np.float64(0.5)``).
  Anything else is a bug and keeps its traceback.
- **Interrupts are one line.** ``interrupt_signals()`` turns SIGINT and SIGTERM into
  ``Interrupted`` (a ``KeyboardInterrupt``), the process exits ``128 + signal`` (130, 143) after
  printing ``limbtrack COMMAND: interrupted (SIGINT)``; a second signal during the clean-up is
  ignored, so the clean-up (workers stopped, partial results saved) is not cut short.
"""

from __future__ import annotations

import argparse
import errno
import os
import re
import signal
import sys
import threading
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterable, Iterator

USER_ERRORS = (ValueError, KeyError, OSError)
"""Exceptions that mean bad input or a bad output path, printed as one line (no traceback)."""

USAGE_ERROR = 2
"""Exit code of a refused input or output (argparse's code for a usage error)."""


class Interrupted(KeyboardInterrupt):
    """A stop requested by a signal (SIGINT: Ctrl-C, SIGTERM: kill); ``signum`` says which.

    A ``KeyboardInterrupt``, so library code that cleans up on Ctrl-C (e.g. the harness stopping
    its workers) does the same for SIGTERM.
    """

    def __init__(self, signum: int = signal.SIGINT) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


RESEND_DELAY = 0.02
"""s after which a signal whose ``Interrupted`` was swallowed by a C callback is sent again."""
LOST_STOP_AFTER = 1.0
"""s after a signal: if the block is still running, its ``Interrupted`` was lost and it is sent again."""


_BLOCKS: list[dict] = []
"""The running ``interrupt_signals`` blocks' states (innermost last)."""


def stop_received(stop: BaseException) -> None:
    """Called by clean-up code that caught ``stop``: when it is the running block's ``Interrupted``,
    the stop is known not to be lost, and ``LOST_STOP_AFTER`` no longer resends the signal, so a
    clean-up that takes longer (a figure saved to PNG and PDF under load) is not cut short."""
    if isinstance(stop, Interrupted) and _BLOCKS:
        _BLOCKS[-1]["received"] = True


@contextmanager
def interrupt_signals() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise ``Interrupted`` in the main thread, once.

    After the first signal the later ones are ignored, so that a second Ctrl-C (or a
    process-group signal arriving twice) can interrupt neither the clean-up nor the exit that
    follows; they stay ignored after the block (the process is about to end). Without a signal
    the previous handlers are restored on exit.

    A handler's exception raised while the main thread is inside a C callback into Python (e.g.
    llvmlite's while numba compiles) cannot propagate: Python hands it to ``sys.unraisablehook``
    and goes on. The hook installed here takes such an ``Interrupted`` back (nothing printed) and
    has the signal sent again from a helper thread, so that it is handled at the main thread's
    next Python step and the stop is not lost. C code may also clear the exception without a
    word; so ``LOST_STOP_AFTER`` s after a signal, if the block has not ended, the signal is sent
    once more (a stop whose clean-up is still running is cut short then, not lost), unless the
    clean-up has said it holds the stop (``stop_received``): then it runs to its end.
    """
    if threading.current_thread() is not threading.main_thread():  # signals reach the main thread only
        yield
        return
    watched = (signal.SIGINT, signal.SIGTERM)
    previous = {s: signal.getsignal(s) for s in watched}
    previous_hook = sys.unraisablehook
    state = {"signum": None, "delivered": False, "ended": False, "watchdog": None, "received": False}

    def resend_if_lost() -> None:
        if not state["ended"] and not state["received"]:
            state["delivered"] = False
            os.kill(os.getpid(), state["signum"])

    def stop(signum: int, frame: object) -> None:
        if state["delivered"]:
            return  # the stop is under way: a later signal must not cut its clean-up short
        state["signum"] = state["signum"] or signum
        state["delivered"] = True
        if state["watchdog"] is None:
            state["watchdog"] = threading.Timer(LOST_STOP_AFTER, resend_if_lost)
            state["watchdog"].daemon = True
            state["watchdog"].start()
        raise Interrupted(state["signum"])

    def swallowed(unraisable) -> None:
        if isinstance(unraisable.exc_value, Interrupted):
            state["delivered"] = False  # sent again once this hook and its C caller have returned
            resend = threading.Timer(RESEND_DELAY, os.kill, args=(os.getpid(), state["signum"]))
            resend.daemon = True
            resend.start()
        else:
            previous_hook(unraisable)

    for s in watched:
        signal.signal(s, stop)
    sys.unraisablehook = swallowed
    _BLOCKS.append(state)
    try:
        yield
    finally:
        _BLOCKS.remove(state)
        state["ended"] = True
        if state["watchdog"] is not None:
            state["watchdog"].cancel()
        sys.unraisablehook = previous_hook
        if state["signum"] is None:
            for s, handler in previous.items():
                signal.signal(s, handler)
        else:
            for s in watched:
                signal.signal(s, signal.SIG_IGN)


_NUMPY_SCALAR = re.compile(r"np\.(?:float|int|uint|bool|str|complex)\w*\(([^()]*)\)")


def plain_numbers(text: str) -> str:
    """``text`` with numpy scalar reprs (``np.float64(0.54)``) replaced by their values (``0.54``)."""
    return _NUMPY_SCALAR.sub(r"\1", text)


def error_message(err: BaseException) -> str:
    """The one-line message for a user error: the message itself, the file and the fix for OS errors."""
    if isinstance(err, KeyError) and err.args:
        return plain_numbers(str(err.args[0]))
    if isinstance(err, OSError) and err.strerror and err.filename is not None:
        where = str(err.filename)
        if err.errno == errno.EROFS:
            return f"{where}: cannot write there ({err.strerror}); pick a folder you can write to"
        if err.errno in (errno.EACCES, errno.EPERM):
            return f"{where}: {err.strerror}; check its permissions or pick another path"
        if err.errno == errno.ENOSPC:
            return f"{where}: {err.strerror}; free some space or pick another folder"
        return f"{where}: {err.strerror}"
    return plain_numbers(str(err))


def _prefix(command: str) -> str:
    return f"limbtrack {command}" if command else "limbtrack"


def report_error(command: str, err: BaseException, stream=None) -> int:
    """Print ``limbtrack COMMAND: error: MESSAGE`` on stderr; returns the exit code (2)."""
    print(f"{_prefix(command)}: error: {error_message(err)}", file=stream or sys.stderr)
    return USAGE_ERROR


def report_interrupt(command: str, stop: KeyboardInterrupt, detail: str = "", stream=None) -> int:
    """Print ``limbtrack COMMAND: interrupted (SIGINT)[; detail]`` on stderr; returns 130 or 143."""
    signum = getattr(stop, "signum", signal.SIGINT)
    text = f"{_prefix(command)}: interrupted ({signal.Signals(signum).name})"
    print(text + (f"; {detail}" if detail else ""), file=stream or sys.stderr, flush=True)
    return 128 + int(signum)


def _probe(folder: Path, option: str, shown: Path) -> None:
    """Create and delete a file in ``folder`` to prove it writable; refuse it otherwise."""
    probe = folder / f".limbtrack-write-test-{uuid.uuid4().hex}"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as err:
        raise PermissionError(f"{option} {shown}: cannot write there ({err.strerror or err}); "
                              "pick a folder you can write to") from None


def _make_folder(folder: Path, option: str, shown: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        blocker = next((p for p in (folder, *folder.parents) if p.exists() and not p.is_dir()), folder)
        raise ValueError(f"{option} {shown}: {blocker} is a file, not a folder; pick another path") from None
    except OSError as err:
        raise PermissionError(f"{option} {shown}: cannot write there ({err.strerror or err}); "
                              "pick a folder you can write to") from None


def check_output_folder(path: Path, option: str = "--out", subfolders: Iterable[str] = ()) -> Path:
    """Create the output folder ``path`` (and ``subfolders`` in it) if missing and prove it writable.

    Call before any work. Raises ``ValueError`` when ``path`` is an existing file and
    ``PermissionError`` when it cannot be written, both naming ``option`` and the fix.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{option} {path}: is a file, not a folder; give a folder for the outputs (created if missing)")
    _make_folder(path, option, path)
    for sub in subfolders:
        _make_folder(path / sub, option, path)
    _probe(path, option, path)
    return path


def check_output_file(path: Path, option: str = "--out", inputs: Iterable[Path] = (),
                      suffix: str | None = None) -> Path:
    """Check the output file ``path`` before any work: its folder is created if missing and
    proved writable; ``path`` must not be a folder nor one of ``inputs`` and, when ``suffix`` is
    given (e.g. ``".csv"``), must end in it. Returns ``path``; raises ``ValueError`` or
    ``PermissionError`` naming ``option`` and the fix.
    """
    path = Path(path)
    if suffix is not None and path.suffix.lower() != suffix.lower():
        raise ValueError(f"{option} {path}: must end in {suffix} (the output is written as {suffix[1:].upper()})")
    if path.is_dir():
        raise ValueError(f"{option} {path}: is a folder; give a file name in it (e.g. {path / ('out' + (suffix or ''))})")
    for source in inputs:
        source = Path(source)
        if source.exists() and path.exists() and path.resolve() == source.resolve():
            raise ValueError(f"{option} {path}: is the input file; choose another path (inputs are never written)")
    folder = path.parent
    _make_folder(folder, option, path)
    _probe(folder, option, path)
    return path


def write_atomic(path: Path, write: Callable[[Path], object]) -> Path:
    """Call ``write(tmp)`` on a temporary name beside ``path``, then rename it to ``path``.

    An interrupted or failed write leaves neither a half-written ``path`` nor the temporary file.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.stem}.{uuid.uuid4().hex}.tmp{path.suffix}")  # the suffix kept: writers go by it
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def plain_help(text: str) -> str:
    """Help text without reStructuredText markup: docstrings reused as help keep their ``literals``."""
    return text.replace("``", "")


class CommandParser(argparse.ArgumentParser):
    """A sub-command's parser whose options are added on first use, its help free of reST markup.

    ``subparsers.add_parser(name, help=..., arguments=add_arguments)`` stores ``add_arguments``
    (``(parser) -> None``); it runs when this command is parsed or its help is shown, so that
    building the whole command line (``limbtrack --help``) imports no command's dependencies.
    Without ``arguments`` it is a plain ``ArgumentParser``.
    """

    def __init__(self, *args, arguments: Callable[[argparse.ArgumentParser], None] | None = None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.pending_arguments = arguments

    def add_pending_arguments(self) -> None:
        """Add the options of ``arguments`` (once)."""
        add, self.pending_arguments = self.pending_arguments, None
        if add is not None:
            add(self)

    def parse_known_args(self, args=None, namespace=None):
        self.add_pending_arguments()
        return super().parse_known_args(args, namespace)

    def format_help(self) -> str:
        self.add_pending_arguments()
        return plain_help(super().format_help())

    def format_usage(self) -> str:
        self.add_pending_arguments()
        return plain_help(super().format_usage())


__all__ = [
    "USER_ERRORS", "USAGE_ERROR", "Interrupted", "interrupt_signals", "plain_numbers", "error_message",
    "report_error", "report_interrupt", "check_output_folder", "check_output_file", "write_atomic",
    "CommandParser", "plain_help",
]
