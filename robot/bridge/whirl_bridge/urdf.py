"""The joints of a URDF as the link describes them: the same joints, order, limits and maximum
speeds as the C++ side's DescribeModel (link/src/twin_wire.cc over twin/src/robot_model.cc), so
that the file backend says in its hello what `whirl sim serve` says for the same URDF.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ElementTree
from typing import Dict, List, Optional

from .backend import BridgeError
from .messages import JointLimits

_MOVING = ("prismatic", "revolute", "continuous")


def _attribute(element: Optional[ElementTree.Element], name: str) -> str:
    return "" if element is None else element.get(name, "")


def _number(text: str, where: str, default: float) -> float:
    if text == "":
        return default
    try:
        value = float(text)
    except ValueError:
        raise BridgeError("%s: '%s' is not a number" % (where, text)) from None
    if not math.isfinite(value):
        raise BridgeError("%s: %s is not finite" % (where, text))
    return value


def _joint_limits(joint: ElementTree.Element, where: str) -> JointLimits:
    """One moving joint: URDF limits (continuous: unbounded) and <limit velocity>."""
    kind = joint.get("type", "")
    limit = joint.find("limit")
    if limit is None and kind != "continuous":
        raise BridgeError(where + ": a %s joint needs <limit lower upper velocity>" % kind)
    velocity = _number(_attribute(limit, "velocity"), where + " <limit velocity>", 0.0)
    if not velocity > 0:
        raise BridgeError(where + ": no finite maximum speed (URDF <limit velocity>): the robot could not check it")
    lower: Optional[float] = None
    upper: Optional[float] = None
    if kind != "continuous":
        lower = _number(_attribute(limit, "lower"), where + " <limit lower>", 0.0)
        upper = _number(_attribute(limit, "upper"), where + " <limit upper>", 0.0)
        if not lower <= upper:
            raise BridgeError(where + ": lower limit %g is above its upper limit %g" % (lower, upper))
    return JointLimits(joint.get("name", ""), lower, upper, velocity, "m" if kind == "prismatic" else "rad")


def _root_link(links: List[str], children: Dict[str, List[ElementTree.Element]], path: str) -> str:
    child_links = {_attribute(j.find("child"), "link") for js in children.values() for j in js}
    roots = [name for name in links if name not in child_links]
    if len(roots) != 1:
        raise BridgeError("%s: %d root links (%s); a robot has one" % (path, len(roots), ", ".join(roots)))
    return roots[0]


def read_urdf_joints(path: str) -> List[JointLimits]:
    """The URDF's joints with one position, depth first from the root (a link's child joints in
    the file's order). Planar and floating joints are refused: the link carries joints of one
    position."""
    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError) as e:
        raise BridgeError("%s: cannot be read as a URDF: %s" % (path, e)) from e
    children: Dict[str, List[ElementTree.Element]] = {}
    for joint in root.findall("joint"):
        _check_type(joint, path)
        children.setdefault(_attribute(joint.find("parent"), "link"), []).append(joint)
    start = _root_link([link.get("name", "") for link in root.findall("link")], children, path)
    return _in_depth_first_order(children, start, path)


def _check_type(joint: ElementTree.Element, path: str) -> None:
    kind = joint.get("type", "")
    if kind not in _MOVING + ("fixed",):
        raise BridgeError("%s: joint '%s' is %s; the link carries fixed, prismatic, revolute and continuous joints"
                          % (path, joint.get("name", ""), kind or "without a type"))


def _in_depth_first_order(children: Dict[str, List[ElementTree.Element]], start: str,
                          path: str) -> List[JointLimits]:
    out: List[JointLimits] = []
    stack: List[ElementTree.Element] = list(reversed(children.get(start, [])))
    while stack:
        joint = stack.pop()
        if joint.get("type") in _MOVING:
            out.append(_joint_limits(joint, "%s: joint '%s'" % (path, joint.get("name", ""))))
        stack.extend(reversed(children.get(_attribute(joint.find("child"), "link"), [])))
    return out
