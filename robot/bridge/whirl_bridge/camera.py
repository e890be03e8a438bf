"""camera_info fields (docs/file-formats.md, camera.yaml) for frames smaller than the camera's: the
camera of an episode's frames (the hello's `episode_camera`) when the robot records them at a
fraction of the size it captures, by the rule of the C++ side (twin/src/shape_renderer.cc,
ScaledCamera).
"""

from __future__ import annotations

import copy
import math
from typing import Any, Dict, Tuple

from .backend import BridgeError

MIN_SIDE_PX = 8  # as ScaledCamera: a scaled image smaller than 8x8 is refused


def check_episode_scale(scale: float) -> None:
    """An episode scale is a finite number in (0, 1]: the frames are never larger than captured."""
    if not (math.isfinite(scale) and 0.0 < scale <= 1.0):
        raise BridgeError("--episode-scale %s: must be > 0 and <= 1" % scale)


def round_half_away(x: float) -> int:
    """std::lround for x >= 0: the nearest integer, halves away from zero (not Python's round(),
    which rounds halves to even)."""
    whole = math.floor(x)
    return int(whole) + (1 if x - whole >= 0.5 else 0)


def scaled_size(width: int, height: int, scale: float) -> Tuple[int, int]:
    """The image's size at `scale`: (round(width * scale), round(height * scale))."""
    return round_half_away(width * scale), round_half_away(height * scale)


def scaled_camera_info(info: Dict[str, Any], scale: float) -> Dict[str, Any]:
    """The camera_info of `info`'s images resized by `scale`, as ScaledCamera computes it: the size
    rounded, then the actual ratios sx = width'/width and sy = height'/height (so that the image's
    edges stay where they were): fx' = fx sx, fy' = fy sy, cx' = (cx + 0.5) sx - 0.5,
    cy' = (cy + 0.5) sy - 0.5. The distortion coefficients are unchanged."""
    check_episode_scale(scale)
    width, height = info["image_width"], info["image_height"]
    w, h = scaled_size(width, height, scale)
    if w < MIN_SIDE_PX or h < MIN_SIDE_PX:
        raise BridgeError("--episode-scale %g leaves %dx%d px of the camera's %dx%d (at least %dx%d needed)"
                          % (scale, w, h, width, height, MIN_SIDE_PX, MIN_SIDE_PX))
    sx, sy = w / width, h / height
    fx, _, cx, _, fy, cy = info["camera_matrix"]["data"][:6]
    scaled = copy.deepcopy(info)
    scaled["image_width"], scaled["image_height"] = w, h
    scaled["camera_matrix"]["data"] = [fx * sx, 0.0, (cx + 0.5) * sx - 0.5,
                                       0.0, fy * sy, (cy + 0.5) * sy - 0.5, 0.0, 0.0, 1.0]
    return scaled
