#!/usr/bin/env python3
"""Clearance between official VISUAL meshes (the real parts' shapes) at given postures:
min distance between the two meshes' vertex sets (an upper bound of the surface distance;
the meshes are fine, 1-3 mm spacing) and a vertex-in-box check against the other's bounding box."""
import os, sys, math
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kin import *
import xml.etree.ElementTree as ET
HERE = os.path.dirname(os.path.abspath(__file__))
O = Urdf(os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'stretch_description_SE3_eoa_wrist_dw3_tool_sg3.urdf'), os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'meshes'))
root = ET.parse(O.path).getroot()
VIS = {}
TRI = {}
for l in root.findall('link'):
    v = l.find('visual')
    if v is None: continue
    g = v.find('geometry')[0]
    if g.tag != 'mesh': continue
    sc = float((g.get('scale') or '1 1 1').split()[0])
    X = Pose(rpy(*[float(a) for a in v.find('origin').get('rpy', '0 0 0').split()]),
             tuple(float(a) for a in v.find('origin').get('xyz', '0 0 0').split())) if v.find('origin') is not None else Pose()
    try:
        tris = read_stl(os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'meshes', os.path.basename(g.get('filename'))))
        VIS[l.get('name')] = [X * scl(sc, p) for p in unique_vertices(tris, 5)]
        TRI[l.get('name')] = [tuple(X * scl(sc, p) for p in t) for t in tris]
    except ValueError as e:
        print('skip', l.get('name'), e)

def q(lift, arm, yaw, pitch, roll):
    d = {'joint_lift': lift, 'joint_wrist_yaw': yaw, 'joint_wrist_pitch': pitch, 'joint_wrist_roll': roll}
    for j in ('joint_arm_l0', 'joint_arm_l1', 'joint_arm_l2', 'joint_arm_l3'): d[j] = arm / 4
    return d

def min_vertex_distance(A, B, cell=0.01):
    grid = {}
    for p in B: grid.setdefault((int(math.floor(p[0] / cell)), int(math.floor(p[1] / cell)), int(math.floor(p[2] / cell))), []).append(p)
    best = 1e9; bp = None
    for p in A:
        k = (int(math.floor(p[0] / cell)), int(math.floor(p[1] / cell)), int(math.floor(p[2] / cell)))
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for r in grid.get((k[0] + dx, k[1] + dy, k[2] + dz), ()):
                        d = (p[0] - r[0]) ** 2 + (p[1] - r[1]) ** 2 + (p[2] - r[2]) ** 2
                        if d < best: best, bp = d, (p, r)
    return (math.sqrt(best), bp) if bp else (None, None)

def closest_on_triangle(p, a, b, c):
    # Ericson, Real-Time Collision Detection, 5.1.5
    ab, ac, ap = sub(b, a), sub(c, a), sub(p, a)
    d1, d2 = dot(ab, ap), dot(ac, ap)
    if d1 <= 0 and d2 <= 0: return a
    bp = sub(p, b); d3, d4 = dot(ab, bp), dot(ac, bp)
    if d3 >= 0 and d4 <= d3: return b
    vc = d1 * d4 - d3 * d2
    if vc <= 0 and d1 >= 0 and d3 <= 0: return add(a, scl(d1 / (d1 - d3), ab))
    cp = sub(p, c); d5, d6 = dot(ab, cp), dot(ac, cp)
    if d6 >= 0 and d5 <= d6: return c
    vb = d5 * d2 - d1 * d6
    if vb <= 0 and d2 >= 0 and d6 <= 0: return add(a, scl(d2 / (d2 - d6), ac))
    va = d3 * d6 - d5 * d4
    if va <= 0 and (d4 - d3) >= 0 and (d5 - d6) >= 0:
        return add(b, scl((d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(c, b)))
    den = 1.0 / (va + vb + vc)
    return add(a, add(scl(vb * den, ab), scl(vc * den, ac)))

CAP = 0.012
_GRIDS = {}
def _grid(tris, cell):
    G = {}
    for t in tris:
        lo = [min(p[i] for p in t) - CAP for i in range(3)]; hi = [max(p[i] for p in t) + CAP for i in range(3)]
        for i in range(int(math.floor(lo[0] / cell)), int(math.floor(hi[0] / cell)) + 1):
            for j in range(int(math.floor(lo[1] / cell)), int(math.floor(hi[1] / cell)) + 1):
                for k in range(int(math.floor(lo[2] / cell)), int(math.floor(hi[2] / cell)) + 1):
                    G.setdefault((i, j, k), []).append(t)
    return G

def point_mesh(P, tris, cell=0.008, key=None):
    if key is not None and key in _GRIDS: G = _GRIDS[key]
    else:
        G = _grid(tris, cell)
        if key is not None: _GRIDS[key] = G
    best = CAP
    for p in P:
        for t in G.get((int(math.floor(p[0] / cell)), int(math.floor(p[1] / cell)), int(math.floor(p[2] / cell))), ()):
            d = norm(sub(p, closest_on_triangle(p, *t)))
            if d < best: best = d
    return best

def clearance(a, b, qq):
    """Min over vertices of each mesh of the distance to the other mesh's triangles (capped at
    CAP); misses edge-edge minima and does not see interpenetration (reported as small)."""
    X = O.fk(qq)
    Xab = X[b].inv() * X[a]          # a's frame in b's frame
    # quick reject with bounding boxes
    la, ha = bounds([Xab * p for p in VIS[a][::7]]); lb, hb = bounds(VIS[b])
    if any(la[i] - hb[i] > CAP + 0.01 or lb[i] - ha[i] > CAP + 0.01 for i in range(3)): return CAP
    A_in_b = [Xab * p for p in VIS[a]]
    Xba = Xab.inv()
    B_in_a = [Xba * p for p in VIS[b]]
    return min(point_mesh(A_in_b, TRI[b], key=b), point_mesh(B_in_a, TRI[a], key=a))

CASES = [
    ('arm 0, yaw 0 (q = 0): yaw housing under the outer tube', 'link_wrist_yaw_bottom', 'link_arm_l4', q(0.3, 0, 0, 0, 0)),
    ('arm 0, yaw 0: yaw housing vs link_arm_l3', 'link_wrist_yaw_bottom', 'link_arm_l3', q(0.3, 0, 0, 0, 0)),
    ('SE3 stow: pitch housing vs link_arm_l0', 'link_wrist_pitch', 'link_arm_l0', q(0.3, 0, 3.0, -0.62, 0)),
    ('SE3 stow: gripper body vs link_arm_l4', 'link_gripper_s3_body', 'link_arm_l4', q(0.3, 0, 3.0, -0.62, 0)),
    ('SE3 stow: gripper body vs link_arm_l0', 'link_gripper_s3_body', 'link_arm_l0', q(0.3, 0, 3.0, -0.62, 0)),
    ('SE3 stow: left finger vs link_arm_l4', 'link_gripper_finger_left', 'link_arm_l4', q(0.3, 0, 3.0, -0.62, 0)),
    ('SE3 stow: left fingertip vs link_mast', 'link_gripper_fingertip_left', 'link_mast', q(0.3, 0, 3.0, -0.62, 0)),
    ('SE3 stow: left fingertip vs link_lift', 'link_gripper_fingertip_left', 'link_lift', q(0.3, 0, 3.0, -0.62, 0)),
    ('yaw 3.0 pitch 0: pitch housing vs link_arm_l0', 'link_wrist_pitch', 'link_arm_l0', q(0.3, 0, 3.0, 0, 0)),
    ('yaw 3.0 pitch 0: gripper body vs link_arm_l4', 'link_gripper_s3_body', 'link_arm_l4', q(0.3, 0, 3.0, 0, 0)),
    ('yaw 3.4 pitch 0 lift 0.23: gripper body vs link_arm_l4', 'link_gripper_s3_body', 'link_arm_l4', q(0.23, 0, 3.4, 0, 0)),
]
if __name__ == '__main__':
    print('Official visual-mesh clearances (vertex-to-triangle distance, m; capped at 0.012):')
    for label, a, b, qq in CASES:
        print('  %-60s %-28s / %-14s %.4f' % (label, a, b, clearance(a, b, qq)))
    # yaw sweeps of the real gripper body / fingers vs the arm tubes
    for pitch in (0.0, -0.62):
        for arm in (0.0, 0.52):
            out = []
            for i in range(0, 24):
                y = round(-1.75 + 0.25 * i, 3)
                qq = q(0.3, arm, y, pitch, 0)
                d = min(clearance(a, b, qq) for a in ('link_gripper_s3_body', 'link_gripper_finger_left', 'link_gripper_finger_right', 'gripper_camera_link', 'link_wrist_pitch')
                        for b in ('link_arm_l0', 'link_arm_l1', 'link_arm_l4'))
                out.append((y, d))
            free = [y for y, d in out if d > 0.005]
            print('  pitch %.2f arm %.2f: real wrist parts >= 5 mm from l0/l1/l4 (vertex distance) for yaw in %.2f .. %.2f (first/last free sample); min per yaw:' % (
                pitch, arm, min(free) if free else float('nan'), max(free) if free else float('nan')))
            print('    ' + ' '.join('%.2f:%.1f' % (y, d * 1e3) for y, d in out))
