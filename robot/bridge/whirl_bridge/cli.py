"""The `whirl-bridge` command: the robot side of the Stretch link on a Stretch (stretch_body and
its RealSense), or on files for tests; `--self-test` checks the robot over the link."""

from __future__ import annotations

import argparse
import sys
import threading
import time
from typing import List, Optional

from .backend import Backend, BridgeError
from .console import USAGE, install_signal_handlers, start_console
from .protocol import DEFAULT_COMMAND_PORT, DEFAULT_STATE_PORT
from .server import RobotServer, ServerOptions


def log_line(line: str) -> None:
    """A line a person at the robot should see, stamped with the time of day."""
    try:
        print("[%s] %s" % (time.strftime("%H:%M:%S"), line), flush=True)
    except OSError:
        pass  # nobody reads the log any more; the robot's loop must go on


def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="whirl-bridge", description=__doc__)
    ap.add_argument("--backend", choices=("stretch", "files"), default="stretch",
                    help="stretch: the robot (stretch_body, pyrealsense2); files: a URDF and a dataset, for tests")
    ap.add_argument("--bind", default="tcp://127.0.0.1:%d" % DEFAULT_COMMAND_PORT,
                    help="command endpoint tcp://HOST:PORT (port 0: a free one)")
    ap.add_argument("--state-port", type=int, default=DEFAULT_STATE_PORT, help="state stream port (0: a free one)")
    ap.add_argument("--keys", default="",
                    help="keys folder (`whirl link keygen`): robot.key_secret, authorized_clients/")
    ap.add_argument("--frame-rate", type=float, default=2.0, help="frames recorded per second during an execute")
    ap.add_argument("--self-test", action="store_true", help="move each joint a little and back, test the watchdog")
    files = ap.add_argument_group("the files backend")
    files.add_argument("--urdf", help="the robot's URDF (joints, limits, maximum speeds)")
    files.add_argument("--files", help="a calibration dataset folder (`whirl calibrate synth --out DIR`)")
    files.add_argument("--start-sample", type=int, default=0,
                       help="the dataset's sample whose joints the robot starts at")
    files.add_argument("--unhomed", action="store_true", help="start not homed (type `home` on stdin)")
    files.add_argument("--contact-at", metavar="JOINT=VALUE", help="a guarded stop where JOINT crosses VALUE")
    args = ap.parse_args(argv)
    _check_backend_options(ap, args)
    return args


def _check_backend_options(ap: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    if args.backend == "files" and not (args.urdf and args.files):
        ap.error("--backend files needs --urdf URDF and --files DATASET_DIR")
    if args.backend == "stretch":
        given = [o for o, v in (("--urdf", args.urdf), ("--files", args.files), ("--unhomed", args.unhomed),
                                ("--contact-at", args.contact_at), ("--start-sample", args.start_sample)) if v]
        if given:
            ap.error("%s: only with --backend files" % ", ".join(given))


def make_backend(args: argparse.Namespace) -> Backend:
    if args.backend == "files":
        from .file_backend import FileBackend, parse_contact
        contact = parse_contact(args.contact_at) if args.contact_at else None
        return FileBackend(args.urdf, args.files, homed=not args.unhomed, start_sample=args.start_sample,
                           contact=contact)
    from .stretch_backend import StretchBackend
    return StretchBackend()


def _serve(backend: Backend, options: ServerOptions, unhomed: bool) -> None:
    server = RobotServer(backend, options)
    quit_event = threading.Event()
    install_signal_handlers(server.submit, quit_event)
    start_console(server.submit, quit_event, log_line)
    log_line("whirl-bridge: %s on %s (state on port %d, frames at %g Hz%s); %s" % (
        server.description.name, server.command_endpoint, server.state_port, options.frame_rate_hz,
        ", not homed" if unhomed else "", USAGE))
    try:
        server.run(quit_event)
    except BaseException:
        if backend.moving():
            backend.halt("the bridge failed")
        raise
    finally:
        server.close()
    log_line("whirl-bridge: stopped")


def _confirm_self_test(args: argparse.Namespace) -> bool:
    if args.backend != "stretch":
        return True
    print("whirl-bridge --self-test moves every joint of the robot, the base included, by 1 cm (2 degrees)\n"
          "and back, then the lift by 1 cm. Clear the space around the robot and keep a hand on the runstop.")
    return input("Type yes to start: ").strip() == "yes"


def main(argv: Optional[List[str]] = None) -> int:
    if hasattr(sys.stdout, "reconfigure"):
        sys.stdout.reconfigure(errors="backslashreplace")
    args = parse_args(argv)
    options = ServerOptions(bind=args.bind, state_port=args.state_port, keys=args.keys,
                            frame_rate_hz=args.frame_rate, log=log_line)
    try:
        options.validate()  # before the robot is touched: a refused bind never starts stretch_body
        if args.self_test and not _confirm_self_test(args):
            print("self-test not started")
            return 2
        backend = make_backend(args)
        try:
            if args.self_test:
                from .self_test import run_self_test
                return run_self_test(backend)
            _serve(backend, options, args.unhomed)
            return 0
        finally:
            backend.close()
    except BridgeError as e:
        print("whirl-bridge: error: %s" % e, flush=True)
        return 2
