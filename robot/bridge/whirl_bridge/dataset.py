"""A calibration dataset folder (docs/file-formats.md, "The calibration dataset folder") as the file
backend plays it: camera.yaml as camera_info fields, and per sample the colour and depth PNGs and
the joints the robot reported when the frame was taken.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import yaml

from .backend import BridgeError


@dataclass
class Sample:
    """One robot pose of the dataset: the joints (name -> m or rad) and its images' paths."""
    joints: Dict[str, float]
    image_path: str
    depth_path: Optional[str]


def _numbers(camera: Dict[str, Any], key: str, n: int, where: str) -> List[float]:
    data = camera.get(key, {}).get("data") if isinstance(camera.get(key), dict) else None
    if not isinstance(data, list) or len(data) != n or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in data):
        raise BridgeError("%s: field '%s.data' must list %d finite numbers" % (where, key, n))
    return [float(x) for x in data]


def _size(camera: Dict[str, Any], key: str, where: str) -> int:
    v = camera.get(key)
    if not isinstance(v, int) or isinstance(v, bool) or v <= 0:
        raise BridgeError("%s: field '%s' must be an integer > 0" % (where, key))
    return v


def read_camera_yaml(path: str) -> Dict[str, Any]:
    """camera.yaml as the camera_info fields of the hello reply (the same keys as the C++ side's
    CameraInfoJson): plumb_bob only, K of the form [fx, 0, cx, 0, fy, cy, 0, 0, 1] with fx, fy > 0."""
    try:
        with open(path) as f:
            camera = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise BridgeError("%s: cannot be read: %s" % (path, e)) from e
    if not isinstance(camera, dict):
        raise BridgeError(path + ": not a YAML mapping")
    width, height = _size(camera, "image_width", path), _size(camera, "image_height", path)
    k = _numbers(camera, "camera_matrix", 9, path)
    if k[1] != 0 or k[3] != 0 or k[6:] != [0, 0, 1] or not (k[0] > 0 and k[4] > 0):
        raise BridgeError(path + ": field 'camera_matrix.data' is not of the form [fx, 0, cx, 0, fy, cy, 0, 0, 1] "
                          "with fx, fy > 0")
    if camera.get("distortion_model") != "plumb_bob":
        raise BridgeError("%s: field 'distortion_model' is '%s'; only plumb_bob is read"
                          % (path, camera.get("distortion_model")))
    d = _numbers(camera, "distortion_coefficients", 5, path)
    return {"image_width": width, "image_height": height,
            "camera_matrix": {"rows": 3, "cols": 3, "data": k},
            "distortion_model": "plumb_bob",
            "distortion_coefficients": {"rows": 1, "cols": 5, "data": d}}


def _sample(j: Any, folder: str, where: str) -> Sample:
    if not isinstance(j, dict):
        raise BridgeError(where + ": not a JSON object")
    if not isinstance(j.get("image"), str):
        raise BridgeError(where + ": field 'image' missing or not a path")
    joints = j.get("joints")
    if not isinstance(joints, dict) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in joints.values()):
        raise BridgeError(where + ": field 'joints' missing or not a mapping of joint name to number; "
                          "the file backend plays the joints each frame was taken at")
    depth = j.get("depth")
    if depth is not None and not isinstance(depth, str):
        raise BridgeError(where + ": field 'depth' must be a path or null")
    sample = Sample({k: float(v) for k, v in joints.items()}, os.path.join(folder, j["image"]),
                    os.path.join(folder, depth) if depth else None)
    for path in (sample.image_path, sample.depth_path):
        if path is not None and not os.path.isfile(path):
            raise BridgeError("%s: no such image file: %s" % (where, path))
    return sample


def _refuse_constant(name: str) -> Any:
    raise ValueError(name + " is not JSON")


def read_samples(folder: str) -> List[Sample]:
    """samples.jsonl: one sample per non-blank line; errors name samples.jsonl:N."""
    path = os.path.join(folder, "samples.jsonl")
    samples: List[Sample] = []
    try:
        with open(path) as f:
            lines = f.readlines()
    except OSError as e:
        raise BridgeError("%s: cannot be read: %s" % (path, e)) from e
    for n, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        where = "%s:%d" % (path, n)
        try:
            j = json.loads(line, parse_constant=_refuse_constant)
        except ValueError as e:
            raise BridgeError("%s: %s" % (where, e)) from e
        samples.append(_sample(j, folder, where))
    if not samples:
        raise BridgeError(path + ": holds no sample")
    return samples
