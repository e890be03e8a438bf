#!/usr/bin/env python3
"""Does each of our collision shapes contain the official geometry it stands for?

Works in L0B at q = 0 (origin at link_arm_l0, axes of base_link; our model's link_arm_l0 frame is
identified with the official one). Each official part (collision mesh; visual mesh listed
separately) is sampled on its surface (vertices + points every ~2 mm on each triangle); a point is
covered if it lies inside some shape (box or cylinder) of the our-model links listed for that part.
'short' = the largest distance by which a sampled point lies outside every such shape (0: covered).
'excess' = how far the shapes that cover the part reach beyond the official points they hold
(per side, -x +x -y +y -z +z, mm): the over-approximation."""
import math, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kin import *
import xml.etree.ElementTree as ET
HERE = os.path.dirname(os.path.abspath(__file__))
O = Urdf(os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'stretch_description_SE3_eoa_wrist_dw3_tool_sg3.urdf'), os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'meshes'))
ROOT = ET.parse(O.path).getroot()

# official link -> our links whose shapes may cover it (at q = 0; arm 0)
MAP = [('link_arm_l0', ['link_arm_l0']), ('link_aruco_top_wrist', ['link_arm_l0']), ('link_aruco_inner_wrist', ['link_arm_l0']),
       ('link_arm_l1', ['link_arm_l0']), ('link_arm_l2', ['link_arm_l0']), ('link_arm_l3', ['link_arm_l0']),
       ('link_arm_l4', ['link_arm_l4', 'link_arm_l0']),
       ('link_wrist_yaw', ['link_wrist_yaw']), ('link_wrist_yaw_bottom', ['link_wrist_yaw']),
       ('link_wrist_pitch', ['link_wrist_pitch']),
       ('link_wrist_roll', ['link_gripper', 'link_wrist_pitch']), ('link_gripper_s3_body', ['link_gripper']),
       ('gripper_camera_link', ['link_gripper']), ('link_aruco_d405', ['link_gripper']),
       ('link_gripper_finger_left', ['link_gripper_finger_left']), ('link_gripper_fingertip_left', ['link_gripper_finger_left']),
       ('link_aruco_fingertip_left', ['link_gripper_finger_left']),
       ('link_gripper_finger_right', ['link_gripper_finger_right']), ('link_gripper_fingertip_right', ['link_gripper_finger_right']),
       ('link_aruco_fingertip_right', ['link_gripper_finger_right']), ('link_mast', ['link_mast'])]

def official_tris(link, which):
    out = []
    if which == 'collision':
        for c in O.links[link]:
            if c['kind'] == 'box':
                v = box_corners(c['size'], c['X'])
                idx = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
                out += [tuple(v[i] for i in t) for t in idx]
            elif c['kind'] == 'mesh':
                out += [tuple(c['X'] * p for p in t) for t in read_stl(c['path'])]
    else:
        for l in ROOT.findall('link'):
            if l.get('name') != link: continue
            v = l.find('visual')
            if v is None: return []
            gm = v.find('geometry')[0]
            if gm.tag != 'mesh': return []
            sc = float((gm.get('scale') or '1 1 1').split()[0])
            try: tris = read_stl(os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'meshes', os.path.basename(gm.get('filename'))))
            except ValueError: return []
            o = v.find('origin')
            X = Pose(rpy(*[float(a) for a in o.get('rpy', '0 0 0').split()]), tuple(float(a) for a in o.get('xyz', '0 0 0').split())) if o is not None else Pose()
            out = [tuple(X * scl(sc, p) for p in t) for t in tris]
    return out

def sample(tris, step=0.002, cap=60000):
    pts = []
    for a, b, c in tris:
        pts += [a, b, c]
        L = max(norm(sub(b, a)), norm(sub(c, a)), norm(sub(c, b)))
        n = min(int(L / step), 40)
        for i in range(1, n):
            for j in range(0, n - i):
                u, v = i / n, j / n
                pts.append(add(a, add(scl(u, sub(b, a)), scl(v, sub(c, a)))))
    if len(pts) > cap: pts = pts[::len(pts) // cap + 1]
    return pts

def shapes_of(W, link, XW, L):
    out = []
    for k, c in enumerate(W.links[link]):
        P = L * XW[link] * c['X']
        if c['kind'] == 'box': out.append(('%s[%d] box' % (link, k), 'box', P, scl(0.5, c['size'])))
        elif c['kind'] == 'cylinder': out.append(('%s[%d] cylinder' % (link, k), 'cyl', P, (c['radius'], c['length'] / 2)))
        elif c['kind'] == 'sphere': out.append(('%s[%d] sphere' % (link, k), 'sph', P, c['radius']))
    return out

def outside(p, shape):
    name, kind, P, h = shape
    q = P.inv() * p
    if kind == 'box': return max(abs(q[i]) - h[i] for i in range(3))
    if kind == 'cyl': return max(math.hypot(q[0], q[1]) - h[0], abs(q[2]) - h[1])
    return norm(q) - h

def run(path):
    W = Urdf(path)
    XW = W.fk({}); L = Pose(I3, XW['link_arm_l0'].t).inv()
    XO = O.fk({}); LO = Pose(I3, XO['link_arm_l0'].t).inv()
    # for links fixed to the base (mast), identify base frames instead of l0 frames
    XWb = W.fk({}); XOb = O.fk({})
    print('\n## %s' % path)
    print('  %-30s %-9s %8s  %-40s %s' % ('official part', 'mesh', 'short mm', 'covered by', 'excess -x +x -y +y -z +z (mm)'))
    for ol, wls in MAP:
        for which in ('collision', 'visual'):
            tris = official_tris(ol, which)
            if not tris: continue
            if ol == 'link_mast':
                pts = [XOb[ol] * p for p in sample(tris)]; Lw = Pose()
            else:
                pts = [LO * (XO[ol] * p) for p in sample(tris)]; Lw = L
            shapes = sum((shapes_of(W, wl, XW, Lw) for wl in wls if wl in W.links), [])
            if not shapes: continue
            worst = 0.0; used = {}
            for p in pts:
                d = [(outside(p, s), s[0]) for s in shapes]
                m = min(d)
                if m[0] > worst: worst = m[0]
                if m[0] <= 1e-9:
                    used.setdefault(m[1], []).append(p)
            # excess: bounds of the covering shapes vs bounds of the points they hold
            ex = []
            for nm, ps in used.items():
                s = [x for x in shapes if x[0] == nm][0]
                name, kind, P, h = s
                loc = [P.inv() * p for p in ps]
                lo, hi = bounds(loc)
                hh = h if kind == 'box' else ((h[0], h[0], h[1]) if kind == 'cyl' else (h, h, h))
                ex.append((nm, (lo[0] + hh[0], hh[0] - hi[0], lo[1] + hh[1], hh[1] - hi[1], lo[2] + hh[2], hh[2] - hi[2])))
            cov = ', '.join(sorted(set(n.split(' ')[0] for n in used)))
            exs = '; '.join('%s: %s' % (n.split(' ')[0].replace('link_', ''), ' '.join('%.0f' % (e * 1e3) for e in v)) for n, v in ex[:3])
            print('  %-30s %-9s %8.1f  %-40s %s' % (ol, which, worst * 1e3, cov[:40], exs))

if __name__ == '__main__':
    for p in sys.argv[1:] or [os.path.join(HERE, '..', '..', 'assets', 'stretch', 'stretch.urdf'), os.path.join(HERE, 'stretch.urdf')]:
        run(p)
