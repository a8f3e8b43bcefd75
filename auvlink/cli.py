"""What every command shares: --version, one clear error line on stderr, clean exits on signals,
a status line for long work."""

from __future__ import annotations

import argparse
import gc
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence

from auvlink import __version__


class UserError(Exception):
    """An error the user can act on: printed as one line, exit status 2 unless given."""

    def __init__(self, message: str, status: int = 2) -> None:
        super().__init__(message)
        self.status = status


SIGNED_LIST = re.compile(r"^-\d[\d.]*(,-?[\d.]+)*$")
"""A value that starts with a minus: -33.86,151.21 (a southern origin), -0.2,0,0 (a current)."""


class Parser(argparse.ArgumentParser):
    """argparse with --version, a one-line error format, and values that start with '-'.

    argparse takes ``--origin -33.86,151.21`` for two options (it knows negative numbers, not
    lists of them); such a value after an option that expects one is given to that option.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.add_argument("--version", action="version", version=f"%(prog)s {__version__}")

    def parse_known_args(self, args=None, namespace=None):  # noqa: D102 - argparse hook
        tokens: list[str] = []
        for token in sys.argv[1:] if args is None else args:
            if tokens and SIGNED_LIST.match(token):
                action = self._option_string_actions.get(tokens[-1])
                if action is not None and action.nargs is None:
                    tokens[-1] = f"{tokens[-1]}={token}"
                    continue
            tokens.append(token)
        return super().parse_known_args(tokens, namespace)

    def error(self, message: str) -> None:  # noqa: D102 - argparse hook
        self.exit(2, f"{self.prog}: error: {message}\n")


class Stop(BaseException):  # noqa: N818 - a control-flow signal, not an error
    """Raised in the main thread by SIGINT/SIGTERM so that finally-blocks close everything.

    A BaseException, like KeyboardInterrupt: the ``except Exception`` guards around parsing
    untrusted datagrams must not swallow a stop request that lands inside them.
    """


def raise_stop_on_signals() -> None:
    """Turn SIGINT and SIGTERM into Stop, so sessions and files are closed on the way out."""

    def handler(signum, frame):
        raise Stop(signal.Signals(signum).name)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


class StopSignal:
    """SIGINT and SIGTERM noted by the handler, raised as Stop only where a loop calls ``check``.

    A Stop raised at any instruction can land between sending a message and counting it, and
    the exit line then disagrees with a recording of the run. The process loops check between
    turns instead; none of their waits lasts more than a few milliseconds.
    """

    def __init__(self) -> None:
        self.name: str | None = None

    def install(self) -> StopSignal:
        signal.signal(signal.SIGINT, self._note)
        signal.signal(signal.SIGTERM, self._note)
        return self

    def _note(self, signum: int, frame: object) -> None:
        self.name = signal.Signals(signum).name

    def check(self) -> None:
        """Raise Stop if a signal came."""
        if self.name is not None:
            raise Stop(self.name)


def freeze_startup_objects() -> None:
    """Leave everything built so far (modules, pymavlink's tables: ~60k objects) out of every
    later garbage collection: a full collection over them stalls a loop for ~20 ms here, four
    lockstep answer timeouts."""
    gc.collect()
    gc.freeze()


def run_main(
    prog: str,
    body: Callable[[], int | None],
    argv: Sequence[str] | None = None,
    runs_until_stopped: bool = True,
) -> int:
    """Run a command body; UserError and Stop become an exit status, not a traceback.

    A process that ``runs_until_stopped`` (a simulator, an autopilot, a recorder) ends its
    normal life on SIGINT or SIGTERM: status 0. A job with an end of its own (an export, a
    mission run) that is stopped says so and exits 128 + the signal, as shells count, so a
    script can tell an interrupted job from a finished one.
    """
    try:
        return int(body() or 0)
    except UserError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return exc.status
    except Stop as stop:
        if runs_until_stopped:
            return 0
        print(f"{prog}: interrupted by {stop}", file=sys.stderr)
        return 128 + signal.Signals[str(stop)].value  # Stop carries the signal's name
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # `groundstation param list | head`: the reader left, not an error
        sys.stderr.close()
        return 0


class StatusLine:
    """What long work is doing and for how long, on one line of stderr rewritten twice a
    second; only on a terminal (a pipe or a log file gets nothing). A context manager."""

    def __init__(self, text: str, stream=None) -> None:
        self.text = text
        self._stream = stream or sys.stderr
        self._started = time.monotonic()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def update(self, text: str) -> None:
        """Say what the work does now."""
        self.text = text

    def _show(self) -> None:
        while not self._stop.wait(0.5):
            elapsed = time.monotonic() - self._started
            print(f"\r\033[K{self.text} ({elapsed:.0f} s)", end="", file=self._stream, flush=True)

    def __enter__(self) -> StatusLine:
        if self._stream.isatty():
            self._thread = threading.Thread(target=self._show, name="status-line", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            print("\r\033[K", end="", file=self._stream, flush=True)
