"""A person at the robot: the bridge's stdin (runstop, release, home, quit) and its signals
(SIGUSR1 presses the runstop; SIGINT, SIGTERM and SIGHUP stop the robot and the bridge), as `whirl sim
serve` reads them (apps/link_command.cc).
"""

from __future__ import annotations

import signal
import sys
import threading
from typing import Callable, TextIO

from .server import CONSOLE_COMMANDS

USAGE = "stdin: runstop, release, home, quit; SIGUSR1: runstop"


def read_console(stream: TextIO, submit: Callable[[str], None], quit_event: threading.Event,
                 log: Callable[[str], None]) -> None:
    """Reads commands until the stream ends; `quit` sets quit_event, the others go to `submit`."""
    for raw in stream:
        line = raw.strip()
        if line == "quit":
            quit_event.set()
        elif line in CONSOLE_COMMANDS:
            submit(line)
        elif line:
            log("console: unknown command '%s' (runstop, release, home, quit)" % line)


def start_console(submit: Callable[[str], None], quit_event: threading.Event, log: Callable[[str], None]) -> None:
    """The console in a daemon thread on stdin."""
    threading.Thread(target=read_console, args=(sys.stdin, submit, quit_event, log),
                     name="console", daemon=True).start()


def install_signal_handlers(submit: Callable[[str], None], quit_event: threading.Event) -> None:
    """From the main thread. The handlers only queue or set a flag (queue.SimpleQueue.put and
    Event.set are safe there); the server's loop acts on them within a turn."""
    def on_quit(signum, frame):
        quit_event.set()

    def on_runstop(signum, frame):
        submit("runstop SIGUSR1")

    signal.signal(signal.SIGINT, on_quit)
    signal.signal(signal.SIGTERM, on_quit)
    signal.signal(signal.SIGHUP, on_quit)  # the terminal (an SSH session) went away: stop, do not die mid-move
    signal.signal(signal.SIGUSR1, on_runstop)
