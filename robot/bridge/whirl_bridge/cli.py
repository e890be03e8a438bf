"""The `whirl-bridge` command: the robot side of the Stretch link on a Stretch (stretch_body and
its RealSense), or on files for tests; `--self-test` checks the robot over the link."""

from __future__ import annotations

import argparse
import sys
import threading
import time
from typing import List, Optional

from .backend import Backend, BridgeError
from .camera import check_episode_scale
from .console import USAGE, install_signal_handlers, start_console
from .protocol import DEFAULT_COMMAND_PORT, DEFAULT_STATE_PORT
from .server import RobotServer, ServerOptions

# The episodes' frames: a quarter of the Stretch's camera (160x120 from 640x480), the size the
# learner works at; the files backend plays the dataset's PNG files undecoded, at their size.
EPISODE_SCALE_DEFAULT = {"stretch": 0.25, "files": 1.0}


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
    ap.add_argument("--episode-scale", type=float, metavar="S",
                    help="record the episodes' frames at S (0 < S <= 1) of the camera's size, the hello's "
                         "episode_camera; default %g with --backend stretch (640x480 -> 160x120, the learner's "
                         "size), %g with files (the only value it accepts)"
                         % (EPISODE_SCALE_DEFAULT["stretch"], EPISODE_SCALE_DEFAULT["files"]))
    ap.add_argument("--self-test", action="store_true", help="move each joint a little and back, test the watchdog")
    stretch = ap.add_argument_group("the stretch backend")
    stretch.add_argument("--camera-serial", metavar="SERIAL", default="",
                         help="the external RealSense's serial number (the robot's own cameras are RealSense "
                              "devices too); without it the bridge lists the connected ones and stops")
    files = ap.add_argument_group("the files backend")
    files.add_argument("--urdf", help="the robot's URDF (joints, limits, maximum speeds)")
    files.add_argument("--files", help="a calibration dataset folder (`whirl calibrate synth --out DIR`)")
    files.add_argument("--start-sample", type=int, default=0,
                       help="the dataset's sample whose joints the robot starts at")
    files.add_argument("--unhomed", action="store_true", help="start not homed (type `home` on stdin)")
    files.add_argument("--contact-at", metavar="JOINT=VALUE", help="a guarded stop where JOINT crosses VALUE")
    args = ap.parse_args(argv)
    _check_backend_options(ap, args)
    _check_episode_scale(ap, args)
    return args


def _check_episode_scale(ap: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """--episode-scale in (0, 1], its backend's default when not given; the files backend only 1."""
    if args.episode_scale is None:
        args.episode_scale = EPISODE_SCALE_DEFAULT[args.backend]
    try:
        check_episode_scale(args.episode_scale)
    except BridgeError as e:
        ap.error(str(e))
    if args.backend == "files" and args.episode_scale != 1.0:
        ap.error("--episode-scale %g: the files backend sends the dataset's PNG files as they are, without "
                 "decoding them, so it accepts only 1" % args.episode_scale)


def _check_backend_options(ap: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    if args.backend == "files" and not (args.urdf and args.files):
        ap.error("--backend files needs --urdf URDF and --files DATASET_DIR")
    if args.backend == "files" and args.camera_serial:
        ap.error("--camera-serial: only with --backend stretch")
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
    return StretchBackend(camera_serial=args.camera_serial, episode_scale=args.episode_scale)


def _serve(backend: Backend, options: ServerOptions, unhomed: bool) -> None:
    server = RobotServer(backend, options)
    quit_event = threading.Event()
    install_signal_handlers(server.submit, quit_event)
    start_console(server.submit, quit_event, log_line)
    episodes = server.description.episodes_camera()
    log_line("whirl-bridge: %s on %s (state on port %d, episode frames %dx%d at %g Hz%s); %s" % (
        server.description.name, server.command_endpoint, server.state_port, episodes["image_width"],
        episodes["image_height"], options.frame_rate_hz, ", not homed" if unhomed else "", USAGE))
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
