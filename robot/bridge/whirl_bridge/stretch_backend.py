"""The real Stretch: stretch_body (the one owner of the hardware) and the external RealSense through
pyrealsense2. The only module that imports either, inside the classes, so the rest of the bridge
runs without them.

Written from stretch_body 0.7.31's source (hello-robot/stretch_body at 6af4f5c: robot.py,
prismatic_joint.py, base.py, trajectories.py, dynamixel_hello_XL430.py, end_of_arm*.py,
stretch_gripper.py, stepper.py, pimu.py, hello_utils.py) and the ROS 2 driver's stop
(stretch_ros2 stretch_core/stretch_driver.py, stop_the_robot_callback).

NOT RUN ON HARDWARE. None of this module has run on a Stretch or a RealSense; the bridge's tests
run the file backend. In particular unverified:
  - every stretch_body call and status key below (read from the source, never executed);
  - the limits and speeds the hello gives: soft_motion_limits['hard'] and the lower of
    params['motion']['max'] and ['trajectory_max'] (its calibrated 'linear' entries when present);
    the base unbounded at its wheels' speed; points beyond the current soft limits (the collision
    manager's) refused;
  - stepping the steppers' waypoint trajectories (lift, arm, base update_trajectory) from the
    server's 5 ms loop while stretch_body's status thread reads them, as the ROS 2 driver does;
  - that the wrist joints' stretch_body radians have the URDF's signs and zeros, and the gripper
    mapping (0 open -> pose 'open', 1 closed -> pose 'close', -100 pct; the reading is the command);
  - waypoints: the points sent (choose_waypoints) are the screened path's corners, every point
    dropped within 5 mm / 0.01 rad of the straight line between those sent; stretch_body drops a
    waypoint within 0.8 s of another (trajectories.WAYPOINT_ISCLOSE_ATOL), so an interval shorter
    than 0.85 s is stretched to 0.85 s (waypoint_times: the same path, slower); that
    stretch_body's interpolation between waypoints (splines for the steppers) stays that close to
    the straight line is NOT verified;
  - the first waypoint replaced by the joint's reading (stretch_body refuses a start farther than
    its distance_tol, 8 mm for the arm, while the link allows 2 cm);
  - the base: travel and heading integrated from its odometry since the bridge started; a segment
    that both translates and rotates is refused (stretch_body's DiffDriveTrajectory does one or
    the other); the base's sentry may slow it below the trajectory's timing;
  - guarded contact: the steppers' 'guarded_event' counters (lift, arm, wheels) at stretch_body's
    default contact thresholds; the Dynamixel joints have no guarded stop here;
  - halt: stop_trajectory, base.set_velocity(0, 0), move_by(0) for lift, arm and wrist (the
    gripper keeps its command, so that a held object is not dropped), push_command;
  - `home` on the console runs robot.home() in the server's loop: the link is deaf until it ends;
  - the camera chosen by its serial number (--camera-serial): the devices listed with
    rs.context().query_devices() and get_info(camera_info.name / serial_number), then
    config.enable_device(serial); a failed pipeline.start() caught as RuntimeError;
  - the camera: a D415/D435 at 640x480, 30 Hz, depth aligned to colour, intrinsics of the colour
    stream; inverse Brown-Conrady with non-zero coefficients is refused (not plumb_bob); a frame's
    PNG encoding (tens of ms) runs in the server's loop at each recorded frame and each capture;
  - the episodes' frames at --episode-scale (0.25: 160x120): cv2.resize with INTER_AREA (colour)
    and INTER_NEAREST_EXACT, else INTER_NEAREST (depth, in mm) to the size of the scaled
    camera_info (camera.scaled_camera_info); that the resized images' pixel centres are where
    that camera_info puts them is NOT verified.
"""

from __future__ import annotations

import importlib
import math
import threading
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from .backend import Backend, BridgeError
from .camera import scaled_camera_info
from .messages import GRIPPER_JOINT, JointLimits, RobotDescription, Trajectory, gripper_limits
from .png import encode_grey16, encode_rgb8
from .protocol import OUT_OF_RANGE, Refusal, bad

WAYPOINT_SPACING_S = 0.85  # above stretch_body's 0.8 s (trajectories.WAYPOINT_ISCLOSE_ATOL)
BASE_TRANSLATE_ATOL_M, BASE_ROTATE_ATOL_RAD = 2e-3, 2e-2  # hello_utils.get_pose_diff's defaults
BASE_HELD = 1e-4  # m or rad: a base "moving" less than this is held (its odometry's noise)
FINISH_GRACE_S = 5.0
FIRST_FRAME_TIMEOUT_S = 5.0
TRANSLATE, ROTATE = "translate_mobile_base", "rotate_mobile_base"
PRISMATIC = {"joint_lift": "lift", "joint_arm": "arm"}
WRIST = {"joint_wrist_yaw": "wrist_yaw", "joint_wrist_pitch": "wrist_pitch", "joint_wrist_roll": "wrist_roll"}
JOINTS = (TRANSLATE, ROTATE) + tuple(PRISMATIC) + tuple(WRIST) + (GRIPPER_JOINT,)


# ---- pure helpers (tested without a robot) ------------------------------------------------------

# How far the joints may leave the screened path between the waypoints sent (stretch_body moves
# through the waypoints it is given; the screen checked every point of the trajectory).
PATH_TOLERANCE = {"m": 0.005, "rad": 0.01}


def chord_deviation(times: Sequence[float], qs: Sequence[Sequence[float]], tolerances: Sequence[float],
                    a: int, b: int) -> Tuple[float, int, int]:
    """The largest deviation, in tolerances, of points a+1..b-1 from the straight line in time
    between points a and b, with the point and joint where it is (-1, -1 when none lies between)."""
    worst, at, joint = 0.0, -1, -1
    for i in range(a + 1, b):
        f = (times[i] - times[a]) / (times[b] - times[a])
        for k, tol in enumerate(tolerances):
            if tol <= 0:
                continue  # not a joint whose path is checked (the gripper)
            off = abs(qs[i][k] - (qs[a][k] + f * (qs[b][k] - qs[a][k]))) / tol
            if off > worst:
                worst, at, joint = off, i, k
    return worst, at, joint


def choose_waypoints(times: Sequence[float], qs: Sequence[Sequence[float]], tolerances: Sequence[float]) -> List[int]:
    """Indices of the points to send: from each kept point the farthest later point such that
    every point between lies within `tolerances` (per joint; 0: unchecked, the gripper) of the
    straight line in time between the two; the first and the last always. The corners of the
    screened path are kept, its straight stretches sent as one segment."""
    last = len(times) - 1
    keep = [0]
    while keep[-1] != last:
        a = keep[-1]
        b = last
        while b > a + 1 and chord_deviation(times, qs, tolerances, a, b)[0] > 1.0:
            b -= 1
        keep.append(b)
    return keep


def waypoint_times(times: Sequence[float], keep: Sequence[int], spacing_s: float = WAYPOINT_SPACING_S) -> List[float]:
    """When to send the kept points: at the trajectory's own times, each interval stretched to at
    least `spacing_s` (stretch_body drops a waypoint closer than 0.8 s to another). The path is
    the same; where its corners were close the robot moves slower than the trajectory asked."""
    out = [0.0]
    for a, b in zip(keep, keep[1:]):
        out.append(out[-1] + max(times[b] - times[a], spacing_s))
    return out


def warp_time(t: float, before: Sequence[float], after: Sequence[float]) -> float:
    """A time of the trajectory (`before`: the kept points' own times) on the stretched timeline
    (`after`: waypoint_times), linear between the kept points."""
    if t <= before[0]:
        return after[0] + (t - before[0])
    for k in range(1, len(before)):
        if t <= before[k]:
            f = (t - before[k - 1]) / (before[k] - before[k - 1]) if before[k] > before[k - 1] else 1.0
            return after[k - 1] + f * (after[k] - after[k - 1])
    return after[-1] + (t - before[-1])


def base_poses(translate: Sequence[float], rotate: Sequence[float]) -> List[Tuple[float, float, float]]:
    """SE(2) poses (x, y, theta) relative to the first, from the base's travel and heading."""
    x = y = 0.0
    poses = [(0.0, 0.0, 0.0)]
    for i in range(1, len(translate)):
        theta = rotate[i - 1] - rotate[0]
        d = translate[i] - translate[i - 1]
        x, y = x + d * math.cos(theta), y + d * math.sin(theta)
        poses.append((x, y, rotate[i] - rotate[0]))
    return poses


class BaseOdometry:
    """The base's travel (m, along its heading) and heading (rad, unwrapped) since the first reading
    of stretch_body's odometry (x, y, theta with theta modulo 2 pi)."""

    def __init__(self) -> None:
        self.travel_m = 0.0
        self.heading_rad = 0.0
        self._last: Optional[Tuple[float, float, float]] = None

    def update(self, x: float, y: float, theta: float) -> None:
        if self._last is not None:
            x0, y0, theta0 = self._last
            self.travel_m += (x - x0) * math.cos(theta0) + (y - y0) * math.sin(theta0)
            self.heading_rad += math.atan2(math.sin(theta - theta0), math.cos(theta - theta0))
        self._last = (x, y, theta)


def gripper_changes(trajectory: Trajectory, closed_now: bool) -> List[Tuple[float, bool]]:
    """(t, closed) where the gripper's command changes (closed when >= 0.5)."""
    if GRIPPER_JOINT not in trajectory.joints:
        return []
    k = trajectory.joints.index(GRIPPER_JOINT)
    changes, state = [], closed_now
    for p in trajectory.points:
        if (p.q[k] >= 0.5) != state:
            state = p.q[k] >= 0.5
            changes.append((p.t_s, state))
    return changes


def _trajectory_speed(trajectory_max: Dict[str, Any], key: str) -> float:
    """stretch_body's waypoint speed limit, the calibrated 'linear' ones included when present."""
    speeds = [trajectory_max[key]]
    if "linear" in trajectory_max:
        speeds += [trajectory_max["linear"][d][key] for d in ("positive", "negative")]
    return min(speeds)


def _limits(name: str, device: Any, max_key: str, trajectory_key: str, unit: str) -> JointLimits:
    """A stepper joint's or a Dynamixel's hard limits and the lower of its maximum and waypoint speeds."""
    lower, upper = device.soft_motion_limits["hard"]
    motion = device.params["motion"]
    speed = min(motion["max"][max_key], _trajectory_speed(motion["trajectory_max"], trajectory_key))
    return JointLimits(name, lower, upper, speed, unit)


def _require(module: str) -> Any:
    """A module of the robot's software, or a BridgeError saying where this backend runs."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise BridgeError("%s is not installed (%s): the stretch backend runs on the robot; "
                          "without one, --backend files" % (module.split(".")[0], e)) from e


# ---- the camera ----------------------------------------------------------------------------------

# The robot's own RealSense cameras (the head's D435i; on a Stretch 3 also the gripper's D405) are
# on the same computer as the external one: the external camera is chosen by its serial number.

def describe_devices(devices: Sequence[Tuple[str, str]]) -> str:
    """The connected RealSense devices, (name, serial) each, as one line of the error messages."""
    if not devices:
        return "none"
    return ", ".join("%s (serial %s)" % (name, serial) for name, serial in devices)


def choose_device(devices: Sequence[Tuple[str, str]], serial: str) -> str:
    """`serial` when a connected device has it; otherwise a BridgeError listing the devices."""
    connected = "connected RealSense devices: %s" % describe_devices(devices)
    if not serial:
        raise BridgeError("no --camera-serial: the robot's own cameras are RealSense devices too, so the "
                          "external camera is chosen by its serial number; %s. Pass --camera-serial with "
                          "the external camera's serial" % connected)
    if serial not in [s for _, s in devices]:
        raise BridgeError("--camera-serial %s: no RealSense device with that serial is connected; %s. "
                          "Pass --camera-serial with the external camera's serial" % (serial, connected))
    return serial


def _connected_devices(rs: Any) -> List[Tuple[str, str]]:
    """(name, serial) of each RealSense device pyrealsense2 sees now."""
    return [(dev.get_info(rs.camera_info.name), dev.get_info(rs.camera_info.serial_number))
            for dev in rs.context().query_devices()]


def _camera_info(intrinsics: Any, rs: Any) -> Dict[str, Any]:
    coeffs = [float(c) for c in list(intrinsics.coeffs)[:5]]
    zero = all(abs(c) < 1e-12 for c in coeffs)
    if intrinsics.model not in (rs.distortion.brown_conrady, rs.distortion.none) and not zero:
        raise BridgeError("RealSense colour stream: distortion %s with coefficients %s is not plumb_bob"
                          % (intrinsics.model, coeffs))
    return {"image_width": intrinsics.width, "image_height": intrinsics.height,
            "camera_matrix": {"rows": 3, "cols": 3, "data": [intrinsics.fx, 0.0, intrinsics.ppx,
                                                             0.0, intrinsics.fy, intrinsics.ppy, 0.0, 0.0, 1.0]},
            "distortion_model": "plumb_bob",
            "distortion_coefficients": {"rows": 1, "cols": 5, "data": [0.0] * 5 if zero else coeffs}}


def opencv_for(scale: float, importer: Callable[[str], Any] = importlib.import_module) -> Any:
    """OpenCV (cv2) when it is importable, else None; a BridgeError when episodes are to be
    resized (`scale` below 1) and it is missing."""
    try:
        return importer("cv2")
    except ImportError as e:
        if scale != 1.0:
            raise BridgeError("--episode-scale %g needs OpenCV (cv2) to resize the episodes' frames (%s): "
                              "install it (sudo apt install python3-opencv), or pass --episode-scale 1" % (scale, e)) from e
        return None


def nearest_interpolation(cv2: Any) -> int:
    """OpenCV's nearest-pixel flag for depth: INTER_NEAREST_EXACT (OpenCV >= 4.5) takes the source
    pixel nearest the destination pixel's centre, as ScaledCamera's (c + 0.5) s - 0.5 assumes;
    plain INTER_NEAREST takes floor(x / s), 1.5 source pixels off at a quarter's size (OpenCV issue
    9096). INTER_NEAREST only where the exact one is missing."""
    return getattr(cv2, "INTER_NEAREST_EXACT", cv2.INTER_NEAREST)


def resize_images(cv2: Any, bgr: Any, depth_mm: Any, size: Tuple[int, int]) -> Tuple[Any, Any]:
    """Colour and depth resized to `size` (width, height): colour by pixel area (cv2.INTER_AREA),
    depth by the nearest pixel (nearest_interpolation: no depth is invented between a near and a
    far surface, and 0, no depth, stays 0)."""
    return (cv2.resize(bgr, size, interpolation=cv2.INTER_AREA),
            cv2.resize(depth_mm, size, interpolation=nearest_interpolation(cv2)))


class RealSenseCamera:
    """The external D415/D435, chosen by its serial number: colour (BGR8) and depth (Z16) at
    640x480 and 30 Hz, depth aligned to colour, the latest pair kept by a thread; frame() encodes
    it as PNGs (depth in millimetres), at the camera's size or resized."""

    def __init__(self, serial: str, cv2: Any = None, width: int = 640, height: int = 480, fps: int = 30) -> None:
        self._np = _require("numpy")
        rs = _require("pyrealsense2")
        self._cv2 = cv2
        self._pipeline = rs.pipeline()
        config = rs.config()
        config.enable_device(choose_device(_connected_devices(rs), serial))
        config.enable_stream(rs.stream.color, width, height, rs.format.bgr8, fps)
        config.enable_stream(rs.stream.depth, width, height, rs.format.z16, fps)
        profile = self._start(config, serial)
        self._mm_per_unit = profile.get_device().first_depth_sensor().get_depth_scale() * 1000.0
        self._align = rs.align(rs.stream.color)
        intrinsics = profile.get_stream(rs.stream.color).as_video_stream_profile().get_intrinsics()
        self.camera_info = _camera_info(intrinsics, rs)
        self._latest: Optional[Tuple[Any, Any]] = None
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="realsense", daemon=True)
        self._thread.start()
        self._wait_for_first_frame(FIRST_FRAME_TIMEOUT_S)

    def _start(self, config: Any, serial: str) -> Any:
        try:
            return self._pipeline.start(config)
        except RuntimeError as e:
            raise BridgeError("RealSense %s: cannot stream colour and depth at 640x480, 30 Hz (%s): is another "
                              "program streaming from it, or is it on a USB 2 port?" % (serial, e)) from e

    def _wait_for_first_frame(self, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if self._latest is not None:
                    return
            time.sleep(0.05)
        self.stop()
        raise BridgeError("RealSense: no aligned colour and depth frame in %.0f s" % timeout_s)

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                aligned = self._align.process(self._pipeline.wait_for_frames())
            except RuntimeError:
                continue  # a frame late (wait_for_frames' timeout): try again
            colour, depth = aligned.get_color_frame(), aligned.get_depth_frame()
            if colour and depth:
                pair = (self._np.asanyarray(colour.get_data()).copy(), self._np.asanyarray(depth.get_data()).copy())
                with self._lock:
                    self._latest = pair

    def frame(self, size: Optional[Tuple[int, int]] = None) -> Tuple[bytes, bytes]:
        """The latest colour and depth as PNGs, resized to `size` (width, height) when given."""
        with self._lock:
            bgr, depth = self._latest  # set before the constructor returned
        depth_mm = self._np.clip(self._np.rint(depth * self._mm_per_unit), 0, 65535).astype(self._np.uint16)
        if size is not None and size != (bgr.shape[1], bgr.shape[0]):
            bgr, depth_mm = resize_images(self._cv2, bgr, depth_mm, size)
        h, w = depth_mm.shape
        return _encode_bgr(bgr), encode_grey16(w, h, depth_mm.astype(">u2").tobytes())

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self._pipeline.stop()


def _encode_bgr(bgr: Any) -> bytes:
    try:
        import cv2
    except ImportError:
        h, w, _ = bgr.shape
        return encode_rgb8(w, h, bgr[:, :, ::-1].tobytes())
    ok, buf = cv2.imencode(".png", bgr, [cv2.IMWRITE_PNG_COMPRESSION, 1])
    if not ok:
        raise BridgeError("PNG encoding of the colour image failed")
    return buf.tobytes()


# ---- the robot ----------------------------------------------------------------------------------

class StretchBackend(Backend):
    """The Stretch through stretch_body (`robot.startup()` takes its process lock: the ROS 2
    driver cannot run beside it) and its external camera (`camera_serial`), whose episodes' frames
    are recorded at `episode_scale` of its size. OpenCV and the camera are checked before the
    robot is started: a wrong serial never touches stretch_body."""

    def __init__(self, camera_serial: str = "", episode_scale: float = 1.0,
                 camera: Optional[RealSenseCamera] = None) -> None:
        cv2 = opencv_for(episode_scale)
        self._camera = camera or RealSenseCamera(camera_serial, cv2)
        self._robot: Any = None
        try:
            self._episode_camera = self._episode_camera_info(episode_scale)
            self._robot = self._start_robot()
            self._wrist = self._dex_wrist()
            self._description = self._describe()
        except BaseException:
            self.close()
            raise
        self._odometry = BaseOdometry()
        self._gripper_closed = False
        self._active = False
        self._begin_s: Optional[float] = None
        self._duration_s = 0.0
        self._changes: List[Tuple[float, bool]] = []
        self._guarded: Dict[str, int] = {}
        self._stop_reason: Optional[str] = None

    def _episode_camera_info(self, scale: float) -> Optional[Dict[str, Any]]:
        """The camera of the episodes' frames (camera.scaled_camera_info), None at scale 1."""
        return None if scale == 1.0 else scaled_camera_info(self._camera.camera_info, scale)

    @staticmethod
    def _start_robot() -> Any:
        robot = _require("stretch_body.robot").Robot()
        if not robot.startup():
            raise BridgeError("stretch_body: robot.startup() failed (another program owning the robot? "
                              "stretch_free_robot_process.py frees it)")
        return robot

    # ---- what the robot is ----------------------------------------------------------------------

    def _dex_wrist(self) -> Dict[str, Any]:
        """The wrist's Dynamixels by protocol joint; the Stretch gripper must be there too."""
        end_of_arm = self._robot.end_of_arm
        wrist = {name: end_of_arm.get_joint(motor) for name, motor in WRIST.items()}
        if None in wrist.values() or end_of_arm.get_joint("stretch_gripper") is None:
            raise BridgeError("stretch_body: the end of arm (%s) lacks a dex wrist or the Stretch gripper"
                              % end_of_arm.name)
        return wrist

    def _describe(self) -> RobotDescription:
        r = self._robot
        base = r.base.params["motion"]
        v_base = min(base["max"]["vel_m"], r.base.motor_rad_to_translate(base["trajectory_max"]["vel_r"]))
        joints = [JointLimits(TRANSLATE, None, None, v_base, "m"),
                  JointLimits(ROTATE, None, None, r.base.translation_to_rotation(v_base), "rad")]
        joints += [_limits(name, getattr(r, device), "vel_m", "vel_m", "m") for name, device in PRISMATIC.items()]
        joints += [_limits(name, motor, "vel", "vel_r", "rad") for name, motor in self._wrist.items()]
        joints.append(gripper_limits())
        return RobotDescription("Stretch %s (stretch_body)" % r.params.get("serial_no", "?"), joints,
                                self._camera.camera_info, self._episode_camera)

    def describe(self) -> RobotDescription:
        return self._description

    def _devices(self) -> Dict[str, Any]:
        """The protocol's joints (but the base and gripper) and their stretch_body devices."""
        devices = {name: getattr(self._robot, device) for name, device in PRISMATIC.items()}
        devices.update(self._wrist)
        return devices

    def joints(self) -> List[float]:
        status = self._robot.base.status
        self._odometry.update(status["x"], status["y"], status["theta"])
        devices = self._devices()
        return ([self._odometry.travel_m, self._odometry.heading_rad] +
                [devices[name].status["pos"] for name in JOINTS[2:-1]] + [1.0 if self._gripper_closed else 0.0])

    def homed(self) -> bool:
        return bool(self._robot.is_homed())

    def runstopped(self) -> bool:
        return bool(self._robot.pimu.status["runstop_event"])

    # ---- what stretch_body cannot do ------------------------------------------------------------

    def accept(self, trajectory: Trajectory) -> Optional[Refusal]:
        keep = self._waypoints(trajectory)
        return self._within_current_limits(trajectory) or self._one_base_motion_at_a_time(trajectory, keep)

    def _waypoints(self, trajectory: Trajectory) -> List[int]:
        """The points to send to stretch_body (choose_waypoints), the gripper unchecked."""
        units = {j.name: j.unit for j in self._description.joints}
        tolerances = [PATH_TOLERANCE.get(units.get(n, ""), 0.0) for n in trajectory.joints]
        return choose_waypoints([p.t_s for p in trajectory.points], [p.q for p in trajectory.points], tolerances)

    def _within_current_limits(self, trajectory: Trajectory) -> Optional[Refusal]:
        """stretch_body clips a goal to its current soft limits (the collision manager's and the
        user's within the hard ones): a point beyond them is refused, never clipped."""
        devices = self._devices()
        for k, name in enumerate(trajectory.joints):
            if name not in devices:
                continue
            lower, upper = devices[name].get_soft_motion_limits()
            for i, p in enumerate(trajectory.points):
                if not lower - 1e-9 <= p.q[k] <= upper + 1e-9:
                    return Refusal(OUT_OF_RANGE, "points[%d] %s: %.6g outside stretch_body's current soft limits "
                                   "[%.6g, %.6g]" % (i, name, p.q[k], lower, upper))
        return None

    def _series(self, trajectory: Trajectory, keep: Sequence[int], name: str, q_now: Sequence[float]) -> List[float]:
        """A joint's positions at the kept points, the first where the joint is."""
        at = q_now[self._description.index(name)]
        if name not in trajectory.joints:
            return [at] * len(keep)
        k = trajectory.joints.index(name)
        return [at] + [trajectory.points[i].q[k] for i in keep[1:]]

    def _one_base_motion_at_a_time(self, trajectory: Trajectory, keep: Sequence[int]) -> Optional[Refusal]:
        q_now = self.joints()
        translate, rotate = (self._series(trajectory, keep, n, q_now) for n in (TRANSLATE, ROTATE))
        for a in range(1, len(keep)):
            dx, dtheta = translate[a] - translate[a - 1], rotate[a] - rotate[a - 1]
            if abs(dx) > BASE_TRANSLATE_ATOL_M and abs(dtheta) > BASE_ROTATE_ATOL_RAD:
                return bad("points[%d..%d]: the base translates %.3g m and rotates %.3g rad at once; stretch_body's "
                           "base trajectory does one or the other" % (keep[a - 1], keep[a], dx, dtheta))
        return None

    # ---- moving ---------------------------------------------------------------------------------

    def begin(self, trajectory: Trajectory) -> None:
        r = self._robot
        r.stop_trajectory()
        keep = self._waypoints(trajectory)
        before = [trajectory.points[i].t_s for i in keep]
        at = waypoint_times([p.t_s for p in trajectory.points], keep)
        q_now = self.joints()
        for device in list(self._devices().values()) + [r.base]:
            device.trajectory.clear()
        self._add_joint_waypoints(trajectory, keep, at, q_now)
        self._add_base_waypoints(trajectory, keep, at, q_now)
        self._changes = [(warp_time(t, before, at), closed) for t, closed in gripper_changes(trajectory, self._gripper_closed)]
        self._guarded = self._guarded_events()
        self._duration_s, self._begin_s, self._stop_reason = at[-1], None, None
        self._active = bool(r.follow_trajectory(move_to_start_point=False))
        r.push_command()
        if not self._active:
            r.stop_trajectory()
            self._stop_reason = ("stretch_body refused the trajectory (robot.follow_trajectory returned False; "
                                 "its log says why)")

    def _add_joint_waypoints(self, trajectory: Trajectory, keep: Sequence[int], at: Sequence[float],
                             q_now: Sequence[float]) -> None:
        for name, device in self._devices().items():
            xs = self._series(trajectory, keep, name, q_now)
            if max(xs) - min(xs) > 1e-9:  # a joint held needs no trajectory
                for t, x in zip(at, xs):
                    device.trajectory.add(t, x)

    def _add_base_waypoints(self, trajectory: Trajectory, keep: Sequence[int], at: Sequence[float],
                            q_now: Sequence[float]) -> None:
        poses = base_poses(*(self._series(trajectory, keep, n, q_now) for n in (TRANSLATE, ROTATE)))
        if any(abs(v) > BASE_HELD for pose in poses for v in pose):
            for t, (x, y, theta) in zip(at, poses):
                self._robot.base.trajectory.add(time=t, x=x, y=y, theta=theta)

    def _guarded_events(self) -> Dict[str, int]:
        r = self._robot
        motors = {"joint_lift": r.lift.motor, "joint_arm": r.arm.motor,
                  "the base's left wheel": r.base.left_wheel, "the base's right wheel": r.base.right_wheel}
        return {name: motor.status["guarded_event"] for name, motor in motors.items()}

    def _guarded_contact(self) -> Optional[str]:
        hit = [name for name, count in self._guarded_events().items() if count != self._guarded.get(name)]
        return "guarded contact: %s (stretch_body's contact threshold)" % ", ".join(hit) if hit else None

    def advance(self, now_s: float) -> None:
        if not self._active:
            return
        if self._begin_s is None:
            self._begin_s = now_s
        r = self._robot
        # stretch_body's status threads step only the Dynamixel trajectories; the steppers' next
        # segments are sent here, as the ROS 2 driver does in its loop.
        for device in (r.lift, r.arm, r.base):
            device.update_trajectory()
        elapsed = now_s - self._begin_s
        while self._changes and self._changes[0][0] <= elapsed:
            self._gripper_closed = self._changes.pop(0)[1]
            r.end_of_arm.pose("stretch_gripper", "close" if self._gripper_closed else "open")
        contact = self._guarded_contact()
        if contact is None and elapsed > self._duration_s + FINISH_GRACE_S:
            contact = "the trajectory had not finished %.0f s after its end" % FINISH_GRACE_S
        if contact is not None:
            self.halt(contact)
            self._stop_reason = contact
        elif elapsed >= self._duration_s and not r.is_trajectory_active():
            self._active = False

    def moving(self) -> bool:
        return self._active

    def halt(self, reason: str) -> None:
        """As the ROS 2 driver's stop_the_robot, after stopping the waypoint trajectories."""
        r = self._robot
        r.stop_trajectory()
        r.base.set_velocity(0.0, 0.0)
        r.lift.move_by(0.0)
        r.arm.move_by(0.0)
        for motor in WRIST.values():
            r.end_of_arm.move_by(motor, 0.0)
        r.push_command()
        self._active = False
        self._changes = []

    def stop_reason(self) -> Optional[str]:
        return self._stop_reason

    def capture_frame(self) -> Tuple[bytes, bytes]:
        return self._camera.frame()

    def episode_frame(self) -> Tuple[bytes, bytes]:
        """A frame at the episode camera's size (resized: resize_images), or the camera's."""
        e = self._episode_camera
        return self._camera.frame(None if e is None else (e["image_width"], e["image_height"]))

    # ---- a person at the robot ------------------------------------------------------------------

    def press_runstop(self) -> None:
        self._robot.pimu.runstop_event_trigger()
        self._robot.push_command()

    def release_runstop(self) -> None:
        self._robot.pimu.runstop_event_reset()
        self._robot.push_command()

    def home(self) -> None:
        if self._active:
            raise BridgeError("not while the robot moves")
        self._robot.home()

    def close(self) -> None:
        """Stops the camera and stretch_body (which releases its process lock)."""
        self._camera.stop()
        if self._robot is not None:
            self._robot.stop()
