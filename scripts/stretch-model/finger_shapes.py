#!/usr/bin/env python3
"""Writes the gripper fingers' collision boxes of assets/stretch/stretch.urdf (in place): per
finger, a box around the official finger's and fingertip's visual meshes (the real parts) + 1 mm,
each in that link's own frame with the fingers open (finger joints at 0.275 rad: 0.09 m between
the fingertips, stretch_body's SG3 open_aperture_m). Open fingers leave the gap between them
free, where the handle goes; the closed fingers move into that gap (assets/stretch/README.md,
"Simplifications"). The official collision prisms are not used: they bulge 2.5 cm outward of the
real fingers (REPORT.md, section 2.2). Needs $WHIRL_OFFICIAL_STRETCH as make_candidate.py does.

    WHIRL_OFFICIAL_STRETCH=DIR python3 finger_shapes.py [URDF]
"""
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_candidate as M  # noqa: E402  (the official model, frames and XML helpers)
from kin import bounds, sub  # noqa: E402

OPEN_RAD = 0.275


def finger_boxes(side):
    """The collision XML of link_gripper_finger_<side>, in that link's frame (our finger frames sit
    0.05 m either side of the gripper's centre and 0.074 m out from the roll joint)."""
    our_f = (0.05 if side == 'left' else -0.05, -0.074, 0.0)
    Xo = M.O.fk({'joint_gripper_finger_left': OPEN_RAD, 'joint_gripper_finger_right': OPEN_RAD})
    xml = ''
    for ln, what in (('link_gripper_finger_' + side, 'finger'), ('link_gripper_fingertip_' + side, 'fingertip')):
        local = [p for t in M.visual_tris(ln) for p in t]
        lo, hi = M.grow(*bounds(local))
        centre_local, size = M.from_lohi(lo, hi)
        Pk = M.L0B * Xo[ln]
        centre = sub(sub(Pk * centre_local, M.roll), our_f)
        xml += M.box_xml('Official link_SG3_gripper_%s_%s, visual mesh (the real part) + 1 mm, in its own frame, '
                         'open (finger joints %s rad: 0.09 m between the fingertips).' % (what, side, M.g(OPEN_RAD, 3)),
                         centre, size, Pk.R)
    return xml


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(M.HERE, '..', '..', 'assets', 'stretch', 'stretch.urdf')
    text = open(path).read()
    for side in ('left', 'right'):
        name = 'link_gripper_finger_' + side
        pattern = re.compile(r'(  <link name="%s">\n)(.*?)(  </link>)' % name, re.S)
        if not pattern.search(text):
            raise SystemExit('%s: no link %s' % (path, name))
        text = pattern.sub(lambda m: m.group(1) + finger_boxes(side) + m.group(3), text, count=1)
    open(path, 'w').write(text)
    print('wrote the fingers of', path)


if __name__ == '__main__':
    main()
