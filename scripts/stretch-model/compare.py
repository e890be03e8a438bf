#!/usr/bin/env python3
"""Compare whirl's simplified Stretch (assets/stretch/stretch.urdf) with Hello Robot's official
SE3 dex-wrist + SG3 description, for the wrist's self-collision with the arm.

Pure Python 3 (no numpy). Usage:
  python3 compare.py [--ours PATH] [--candidate PATH ...] [--quick]
Reads the official URDF and its STL collision meshes from ./official (extracted from the
hello-robot/stretch_urdf mirror), computes mesh bounds, maps the official wrist geometry onto
each whirl model's link frames, and checks postures and yaw sweeps with GJK distances.
"""
import argparse, math, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kin import *

HERE = os.path.dirname(os.path.abspath(__file__))
OFFICIAL = os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'stretch_description_SE3_eoa_wrist_dw3_tool_sg3.urdf')
MESHES = os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'meshes')
SELF_CLEARANCE = 0.005   # ScreenOptions::self_clearance_m

def f3(v, nd=4): return '(' + ', '.join(('%+.' + str(nd) + 'f') % x for x in v) + ')'

# ------------------------------------------------------------------------------------------
# Models: links -> list of parts (name, Convex in link frame, convex?)
# ------------------------------------------------------------------------------------------
class Model:
    def __init__(self, urdf, kind):
        self.u, self.kind = urdf, kind
        self.parts = {}          # link -> [(label, Convex hull, [triangle Convex] or None)]
        for link, cols in urdf.links.items():
            ps = []
            for k, c in enumerate(cols):
                label = '%s[%d]' % (link, k)
                if c['kind'] == 'box':
                    ps.append((label, convex_from_box(label, c['size'], c['X']), None))
                elif c['kind'] == 'cylinder':
                    ps.append((label, convex_from_cylinder(label, c['radius'], c['length'], c['X']), None))
                elif c['kind'] == 'sphere':
                    ps.append((label, convex_from_sphere(label, c['radius'], c['X']), None))
                elif c['kind'] == 'mesh':
                    tris = read_stl(c['path'])
                    hull = convex_from_mesh(label + ':' + os.path.basename(c['path']), tris, c['X'], c['scale'])
                    vs = hull.verts
                    convex, _ = is_convex([tuple(c['X'] * v for v in t) for t in tris], vs, 1e-6)
                    tri_parts = None
                    if not convex:
                        tri_parts = [convex_from_mesh(label + ':tri', [tuple(v for v in t)], c['X'], c['scale']) for t in tris]
                    ps.append((label + ':' + os.path.basename(c['path']), hull, tri_parts))
            if ps: self.parts[link] = ps

    def q(self, lift, arm, yaw, pitch, roll):
        if self.kind == 'official':
            d = {'joint_lift': lift, 'joint_wrist_yaw': yaw, 'joint_wrist_pitch': pitch, 'joint_wrist_roll': roll}
            for j in ('joint_arm_l0', 'joint_arm_l1', 'joint_arm_l2', 'joint_arm_l3'): d[j] = arm / 4
            return d
        return {'joint_lift': lift, 'joint_arm': arm, 'joint_wrist_yaw': yaw, 'joint_wrist_pitch': pitch, 'joint_wrist_roll': roll}

    def subtree(self, link):
        out, todo = set(), [link]
        while todo:
            l = todo.pop(); out.add(l)
            todo += [j['child'] for j in self.u.joints.values() if j['parent'] == l]
        return out

FAR = 0.05   # pairs whose bounding spheres are this far apart are reported as "far" (this value)

def _sphere(c):
    if c.sphere is not None: return c.sphere
    n = len(c.verts); m = scl(1.0 / n, (sum(v[0] for v in c.verts), sum(v[1] for v in c.verts), sum(v[2] for v in c.verts)))
    return m, max(norm(sub(v, m)) for v in c.verts)

def link_distance(M, X, a, b, stop=None):
    """Smallest signed distance between the parts of links a and b at poses X; (d, part_a, part_b).
    Distances above FAR are capped at FAR."""
    best = (1e9, None, None)
    for la, ca, ta in M.parts[a]:
        if not hasattr(ca, '_bs'): ca._bs = _sphere(ca)
        A = None
        for lb, cb, tb in M.parts[b]:
            if not hasattr(cb, '_bs'): cb._bs = _sphere(cb)
            lbnd = norm(sub(X[a] * ca._bs[0], X[b] * cb._bs[0])) - ca._bs[1] - cb._bs[1]
            if lbnd > FAR:
                if FAR < best[0]: best = (FAR, la, lb)
                continue
            if A is None: A = ca.placed(X[a])
            B = cb.placed(X[b])
            d = distance(A, B)
            if d <= 0 and (ta or tb):
                # a non-convex mesh: its hull overlaps; measure the triangles themselves
                AA = [t.placed(X[a]) for t in ta] if ta else [A]
                BB = [t.placed(X[b]) for t in tb] if tb else [B]
                d = min(gjk_distance(p, r) for p in AA for r in BB)
                if d <= 1e-9:   # touching surfaces: report the hull's SAT depth as the overlap
                    d = min(sat_depth(A, B)[0], 0.0)
            if d < best[0]: best = (d, la, lb)
    return best

def rigid_groups(M):
    """Official model: links joined by fixed joints (and the fingers' zero-range revolute joints)
    form one rigid body; returns {link: group root link}."""
    g = {}
    for l in M.u.link_order:
        r = l
        while r in M.u.parent_joint:
            j = M.u.parent_joint[r]
            rigid = j['type'] == 'fixed' or (j['lower'] is not None and j['lower'] == j['upper'])
            if not rigid: break
            r = j['parent']
        g[l] = r
    return g

def group_pairs(M, wrist_root_joint='joint_wrist_yaw'):
    """Official model: pairs of links in different, non-adjacent rigid groups, one below the yaw joint."""
    g = rigid_groups(M)
    wr = M.subtree(M.u.joints[wrist_root_joint]['child'])
    def gadj(a, b):
        ga, gb = g[a], g[b]
        if ga == gb: return True
        ja, jb = M.u.parent_joint.get(ga), M.u.parent_joint.get(gb)
        return (ja is not None and g[ja['parent']] == gb) or (jb is not None and g[jb['parent']] == ga)
    links = [l for l in M.u.link_order if l in M.parts]
    pairs = []
    for i, a in enumerate(links):
        for b in links[i+1:]:
            if not (a in wr or b in wr): continue
            if gadj(a, b): continue
            pairs.append((a, b) if a in wr else (b, a))
    return pairs

def wrist_pairs(M, wrist_root_joint='joint_wrist_yaw'):
    if M.kind == 'official': return group_pairs(M, wrist_root_joint)
    """Non-adjacent pairs (project rule) with one link below the wrist yaw joint."""
    wr = M.subtree(M.u.joints[wrist_root_joint]['child'])
    links = [l for l in M.u.link_order if l in M.parts]
    pairs = []
    for i, a in enumerate(links):
        for b in links[i+1:]:
            if (a in wr) == (b in wr) and not (a in wr and b in wr): continue
            if M.u.adjacent(a, b): continue
            pairs.append((a, b) if a in wr else (b, a))
    return pairs

def check(M, q, pairs, skip=()):
    X = M.u.fk(q)
    res = []
    for a, b in pairs:
        if (a, b) in skip: continue
        d, pa, pb = link_distance(M, X, a, b)
        res.append((d, a, b, pa, pb))
    res.sort()
    return res

# ------------------------------------------------------------------------------------------
# Official geometry mapped onto a whirl-style model (frames parallel to B at q = 0)
# ------------------------------------------------------------------------------------------
OFFICIAL_TO_OURS = {   # official link -> our link that must contain it
    'link_arm_l0': 'link_arm_l0', 'link_aruco_top_wrist': 'link_arm_l0', 'link_aruco_inner_wrist': 'link_arm_l0',
    'link_wrist_yaw': 'link_wrist_yaw', 'link_wrist_yaw_bottom': 'link_wrist_yaw',
    'link_wrist_pitch': 'link_wrist_pitch',
    'link_wrist_roll': 'link_gripper', 'link_gripper_s3_body': 'link_gripper', 'gripper_camera_link': 'link_gripper',
    'link_aruco_d405': 'link_gripper',
    'link_gripper_finger_left': 'link_gripper_finger_left', 'link_gripper_fingertip_left': 'link_gripper_finger_left',
    'link_aruco_fingertip_left': 'link_gripper_finger_left',
    'link_gripper_finger_right': 'link_gripper_finger_right', 'link_gripper_fingertip_right': 'link_gripper_finger_right',
    'link_aruco_fingertip_right': 'link_gripper_finger_right',
}

def official_frames(O):
    """Official frames at q = 0 in L0B: origin at link_arm_l0's origin, axes of base_link."""
    X = O.u.fk({})
    L0B = Pose(I3, X['link_arm_l0'].t).inv()
    return X, L0B

def official_anchors(O):
    """Points (L0B) where each of our link frames sits on the official robot at q = 0."""
    X, L0B = official_frames(O)
    yaw = (L0B * X['link_wrist_yaw']).t
    pitch_o = (L0B * X['link_wrist_pitch']).t
    pitch_axis = mv((L0B * X['link_wrist_pitch']).R, O.u.joints['joint_wrist_pitch']['axis'])
    # the point of the pitch axis on the (vertical) yaw axis line
    s = dot(sub((yaw[0], yaw[1], pitch_o[2]), pitch_o), pitch_axis)
    pitch = add(pitch_o, scl(s, pitch_axis))
    roll = (L0B * X['link_wrist_roll']).t
    return {'link_arm_l0': (0.0, 0.0, 0.0), 'link_arm_l4': (0.0, 0.0, 0.0), 'link_wrist_yaw': yaw,
            'link_wrist_pitch': pitch, 'link_gripper': roll}

def official_in_our_frames(O, W):
    """{our link: [(official part label, vertices in our link frame)]}, official geometry at q=0
    placed so that the official anchor point of each of our links coincides with its frame."""
    X, L0B = official_frames(O)
    anc = official_anchors(O)
    XW = W.u.fk({})
    ours_l0 = XW['link_arm_l0']
    out = {}
    for ol, wl in OFFICIAL_TO_OURS.items():
        if ol not in O.parts or wl not in W.u.links: continue
        # anchor: for fingers, the gripper's anchor plus our finger joint's offset in link_gripper
        if wl in anc: a, w_off = anc[wl], (0, 0, 0)
        else:
            a = anc['link_gripper']
            w_off = sub(XW[wl].t, XW['link_gripper'].t)     # B-parallel at q = 0
        P = L0B * X[ol]
        for label, hull, tris in O.parts[ol]:
            vs = [sub(sub(P * v, a), w_off) for v in hull.verts]
            out.setdefault(wl, []).append((ol + ':' + label.split(':')[-1], vs))
    return out

def containment(O, W):
    """For each of our links: does some one box of ours contain each official part, and by how much
    does that box exceed the part (per side, m)?"""
    mapped = official_in_our_frames(O, W)
    rows = []
    for wl, items in mapped.items():
        boxes = [(k, c) for k, c in enumerate(W.u.links[wl]) if c['kind'] == 'box']
        for label, vs in items:
            lo, hi = bounds(vs)
            best = None
            for k, c in boxes:
                iX = c['X'].inv(); h = scl(0.5, c['size'])
                loc = [iX * v for v in vs]
                llo, lhi = bounds(loc)
                short = max(max(llo[i] * -1 - h[i] for i in range(3)), max(lhi[i] - h[i] for i in range(3)))
                # exceed per side in the box frame: (-x, +x, -y, +y, -z, +z)
                exceed = (llo[0] + h[0], h[0] - lhi[0], llo[1] + h[1], h[1] - lhi[1], llo[2] + h[2], h[2] - lhi[2])
                cand = (short, k, exceed)
                if best is None or cand[0] < best[0]: best = cand
            rows.append((wl, label, lo, hi, best))
    return rows

# ------------------------------------------------------------------------------------------
def intervals(xs, flags):
    """Runs of consecutive True flags as (x_first, x_last)."""
    out, start = [], None
    for x, f in zip(xs, flags):
        if f and start is None: start = x
        if not f and start is not None: out.append((start, prev)); start = None
        prev = x
    if start is not None: out.append((start, prev))
    return out

def fmt_iv(iv): return ', '.join('[%.3f, %.3f]' % (a, b) for a, b in iv) if iv else 'none'

def sweep(M, pairs, lift, arm, pitch, roll, yaws):
    mins = []
    worst = {}
    for y in yaws:
        r = check(M, M.q(lift, arm, y, pitch, roll), pairs)
        mins.append(r[0][0])
        for d, a, b, pa, pb in r:
            k = (a, b)
            if d < SELF_CLEARANCE and (k not in worst or d < worst[k][0]): worst[k] = (d, y)
    return mins, worst

POSTURE_YAWS = [-1.75, -0.5, 0.0, 1.65, 3.0, 3.4, 4.0]
POSTURE_PITCHES = [0.0, -1.57, 0.56]
STOWS = [('SE3 dw3+sg3 stow (robot_params_SE3.py:334-341)', 0.3, 0.0, 3.0, -0.62, 0.0),
         ('robot-level default stow (robot_params_SE3.py:973-981, overridden for SE3 dw3)', 0.23, 0.0, 3.4, 0.0, 0.0)]

def report_model(M, name, quick=False, body_only=False):
    pairs = wrist_pairs(M)
    print('\n### %s: %s' % (name, M.u.path))
    print('non-adjacent pairs with a wrist link: %d' % len(pairs))
    print('\n#### Postures (lift 0.3, arm 0, roll 0): nearest pair, and all pairs closer than %.0f mm' % (SELF_CLEARANCE * 1e3))
    for p in POSTURE_PITCHES:
        for y in POSTURE_YAWS:
            r = check(M, M.q(0.3, 0.0, y, p, 0.0), pairs)
            bad = [x for x in r if x[0] < SELF_CLEARANCE]
            s = '; '.join('%s/%s %+.1f mm (%s vs %s)' % (a, b, d * 1e3, pa.split(':')[-1], pb.split(':')[-1]) for d, a, b, pa, pb in bad[:6])
            print('  pitch %+5.2f yaw %+5.2f: min %+6.1f mm %s%s' % (p, y, r[0][0] * 1e3, '%s/%s' % (r[0][1], r[0][2]),
                  ('  | < 5 mm: ' + s) if bad else ''))
    print('\n#### Stow postures')
    for label, lift, arm, y, p, rl in STOWS:
        r = check(M, M.q(lift, arm, y, p, rl), pairs)
        print('  %s: lift %.2f arm %.2f yaw %.2f pitch %.2f roll %.2f' % (label, lift, arm, y, p, rl))
        for d, a, b, pa, pb in r[:8]:
            print('      %+7.1f mm  %s / %s   (%s vs %s)' % (d * 1e3, a, b, pa.split(':')[-1], pb.split(':')[-1]))
    step = 0.05 if quick else (0.025 if M.kind == 'official' else 0.01)
    yaws = [round(-1.75 + i * step, 4) for i in range(int(round(5.75 / step)) + 1)]
    print('\n#### Yaw sweep -1.75 .. 4.00 step %.3f (lift 0.3)' % step)
    for arm, p, rl in [(0.0, 0.0, 0.0), (0.52, 0.0, 0.0), (0.0, -0.62, 0.0), (0.0, -1.57, 0.0), (0.0, 0.56, 0.0)]:
        mins, worst = sweep(M, pairs, 0.3, arm, p, rl, yaws)
        print('  arm %.2f pitch %+.2f roll %+.2f: overlap (d<0) at yaw %s; closer than 5 mm at %s' % (
            arm, p, rl, fmt_iv(intervals(yaws, [m < 0 for m in mins])), fmt_iv(intervals(yaws, [m < SELF_CLEARANCE for m in mins]))))
        for (a, b), (d, y) in sorted(worst.items(), key=lambda kv: kv[1][0])[:8]:
            print('        worst %s/%s: %+.1f mm at yaw %.2f' % (a, b, d * 1e3, y))


# ------------------------------------------------------------------------------------------
def all_pairs(M):
    links = [l for l in M.u.link_order if l in M.parts]
    return [(a, b) for i, a in enumerate(links) for b in links[i+1:] if not M.u.adjacent(a, b)]

def free_yaw_map(M, pairs, pitches, rolls, arms, lift=0.3, step=0.05):
    """For each pitch: the yaw intervals where every roll in rolls and arm in arms is (a) free of
    overlap and (b) at least SELF_CLEARANCE from every pair."""
    yaws = [round(-1.75 + i * step, 4) for i in range(int(round(5.75 / step)) + 1)]
    print('  lift %.2f, rolls %s, arms %s; yaw step %.3f' % (lift, rolls, arms, step))
    for p in pitches:
        mins = []
        for y in yaws:
            m = 1e9
            for r in rolls:
                for a in arms:
                    m = min(m, check(M, M.q(lift, a, y, p, r), pairs)[0][0])
            mins.append(m)
        print('  pitch %+5.2f: no overlap at yaw %s; >= 5 mm at yaw %s' % (
            p, fmt_iv(intervals(yaws, [m >= 0 for m in mins])), fmt_iv(intervals(yaws, [m >= SELF_CLEARANCE for m in mins]))))

class MT64:
    """std::mt19937_64, for samples drawn like the project's tests (not the same order of draws)."""
    def __init__(self, seed):
        self.mt = [0] * 312; self.i = 312; self.mt[0] = seed & 0xFFFFFFFFFFFFFFFF
        for k in range(1, 312):
            self.mt[k] = (6364136223846793005 * (self.mt[k-1] ^ (self.mt[k-1] >> 62)) + k) & 0xFFFFFFFFFFFFFFFF
    def next(self):
        if self.i >= 312:
            for k in range(312):
                x = (self.mt[k] & 0xFFFFFFFF80000000) | (self.mt[(k+1) % 312] & 0x7FFFFFFF)
                xa = x >> 1
                if x & 1: xa ^= 0xB5026F5AA96619E9
                self.mt[k] = self.mt[(k + 156) % 312] ^ xa
            self.i = 0
        y = self.mt[self.i]; self.i += 1
        y ^= (y >> 29) & 0x5555555555555555; y ^= (y << 17) & 0x71D67FFFEDA60000
        y ^= (y << 37) & 0xFFF7EEE000000000; y ^= y >> 43
        return y & 0xFFFFFFFFFFFFFFFF
    def uniform(self): return self.next() / 18446744073709551616.0

def project_test_replica(M, n=1000, seed=11):
    """tests/twin/robot_model_test.cc CommonPosturesAreFreeOfSelfCollision: its 6 postures, n random
    postures in its ranges (lift 0.3..1.1, arm 0..0.52, yaw -0.5..1.65, pitch -1.57..0.56, roll
    +-3.14), every non-adjacent pair, overlap = distance < 0 (the test's OBB test); and its last
    expectation, that posture(0.6, 0.1, pi, 0, 0) overlaps."""
    pairs = all_pairs(M)
    fixed = [(0, 0, 0, 0, 0), (0.6, 0.05, 0, 0, 0), (0.6, 0.52, 0, -1.57, 0), (0.8, 0.3, math.pi / 2, 0, math.pi / 2),
             (1.1, 0, 0, -1.57, 3.14), (0.4, 0.2, -0.5, 0.56, 1.0)]
    rng = MT64(seed)
    rand = [(0.3 + 0.8 * rng.uniform(), 0.52 * rng.uniform(), -0.5 + 2.15 * rng.uniform(), -1.57 + 2.13 * rng.uniform(),
             -3.14 + 6.28 * rng.uniform()) for _ in range(n)]
    bad_overlap, bad_clear = [], []
    for k, c in enumerate(fixed + rand):
        r = check(M, M.q(*c), pairs)
        if r[0][0] < 0: bad_overlap.append((c, r[0]))
        if r[0][0] < SELF_CLEARANCE: bad_clear.append((c, r[0]))
    fo = [b for b in bad_overlap if b[0] in fixed]
    print('  fixed postures overlapping: %d of 6%s' % (len(fo), ''.join('\n      %s: %s/%s %+.1f mm' % (
        tuple(round(v, 2) for v in c), d[1], d[2], d[0] * 1e3) for c, d in fo)))
    ro = [b for b in bad_overlap if b[0] not in fixed]
    rc = [b for b in bad_clear if b[0] not in fixed]
    print('  random postures overlapping (the test fails on any): %d of %d; closer than 5 mm (the screen): %d' % (len(ro), n, len(rc)))
    if ro:
        ps = sorted(c[3] for c, _ in ro)
        print('    overlaps occur at pitch %.2f .. %.2f; by pair: %s' % (ps[0], ps[-1], ', '.join(
            '%s %d' % (k, v) for k, v in sorted(_count(['%s/%s' % (d[1], d[2]) for _, d in ro]).items(), key=lambda kv: -kv[1]))))
        print('    with pitch <= 0.30 instead: %d overlaps' % sum(1 for c, _ in ro if c[3] <= 0.30))
    if rc:
        print('    < 5 mm by pair: %s' % ', '.join('%s %d' % (k, v) for k, v in sorted(_count(['%s/%s' % (d[1], d[2]) for _, d in rc]).items(), key=lambda kv: -kv[1])))
    r = check(M, M.q(0.6, 0.1, math.pi, 0, 0), pairs)
    print('  posture(0.6, 0.1, pi, 0, 0): nearest %s/%s %+.1f mm -> the test\'s EXPECT_FALSE(SelfOverlaps(...).empty()) %s' % (
        r[0][1], r[0][2], r[0][0] * 1e3, 'holds' if r[0][0] < 0 else 'FAILS (no overlap any more)'))

def _count(xs):
    d = {}
    for x in xs: d[x] = d.get(x, 0) + 1
    return d

def lowest_lift(M, yaw, pitch, arm=0.0, roll=0.0):
    pairs = wrist_pairs(M)
    lo, hi = 0.0, 1.1
    if check(M, M.q(hi, arm, yaw, pitch, roll), pairs)[0][0] < SELF_CLEARANCE: return None
    if check(M, M.q(lo, arm, yaw, pitch, roll), pairs)[0][0] >= SELF_CLEARANCE: return 0.0
    for _ in range(30):
        mid = (lo + hi) / 2
        if check(M, M.q(mid, arm, yaw, pitch, roll), pairs)[0][0] >= SELF_CLEARANCE: hi = mid
        else: lo = mid
    return hi

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--ours', default=os.path.join(HERE, '..', '..', 'assets', 'stretch', 'stretch.urdf'))
    ap.add_argument('--candidate', action='append', default=[])
    ap.add_argument('--quick', action='store_true')
    ap.add_argument('--skip-official', action='store_true')
    args = ap.parse_args()
    O = Model(Urdf(OFFICIAL, MESHES), 'official')

    print('# Official model:', OFFICIAL)
    print('\n## Official collision meshes, bounds in their own link frame and in L0B '
          '(origin link_arm_l0, axes of base_link; q = 0, arm 0)')
    X, L0B = official_frames(O)
    for ol in ['link_arm_l4', 'link_arm_l3', 'link_arm_l2', 'link_arm_l1', 'link_arm_l0', 'link_aruco_top_wrist',
               'link_aruco_inner_wrist', 'link_wrist_yaw', 'link_wrist_yaw_bottom', 'link_wrist_pitch', 'link_wrist_roll',
               'link_gripper_s3_body', 'gripper_camera_link', 'link_aruco_d405', 'link_gripper_finger_left',
               'link_gripper_fingertip_left', 'link_aruco_fingertip_left', 'link_gripper_finger_right',
               'link_gripper_fingertip_right', 'link_aruco_fingertip_right', 'link_lift', 'base_link']:
        P = L0B * X[ol]
        for c, (label, hull, tris) in zip(O.u.links[ol], O.parts[ol]):
            vs = hull.verts
            loc = [c['X'].inv() * v for v in vs]
            lo0, hi0 = bounds(loc); lo, hi = bounds([P * v for v in vs])
            if c['kind'] == 'mesh':
                t = read_stl(c['path'])
                desc = '%s: %d triangles, %d vertices, %s' % (os.path.basename(c['path']), len(t), len(vs),
                        'axis-aligned box' if is_aabb_box(loc) else ('convex' if tris is None else 'NOT convex (hull %d verts)' % len(vs)))
            else:
                desc = '%s %s' % (c['kind'], c.get('size'))
            print('  %-28s %s' % (ol, desc))
            print('  %-28s   link frame lo %s hi %s | L0B lo %s hi %s' % ('', f3(lo0), f3(hi0), f3(lo), f3(hi)))

    print('\n## Official joint origins (verbatim) and the joints in L0B at q = 0')
    for jn in ['joint_lift', 'joint_arm_l4', 'joint_arm_l3', 'joint_arm_l2', 'joint_arm_l1', 'joint_arm_l0', 'joint_wrist_yaw',
               'joint_wrist_yaw_bottom', 'joint_wrist_pitch', 'joint_wrist_roll', 'joint_gripper_s3_body',
               'joint_gripper_finger_left', 'joint_gripper_finger_right', 'joint_grasp_center']:
        j = O.u.joints[jn]
        P = L0B * X[j['child']]
        print('  %-26s %-9s xyz %s axis %s -> child origin in L0B %s, axis in L0B %s' % (
            jn, j['type'], f3(j['X'].t, 6), j['axis'], f3(P.t), f3(mv(P.R, j['axis']), 3)))
    anc = official_anchors(O)
    print('  anchors (L0B): ' + '; '.join('%s %s' % (k, f3(v)) for k, v in anc.items()))
    Xb = O.u.fk({})
    print('  base_link frame: link_lift %s, link_arm_l4 %s, link_arm_l0 %s, link_grasp_center %s' % (
        f3(Xb['link_lift'].t), f3(Xb['link_arm_l4'].t), f3(Xb['link_arm_l0'].t), f3(Xb['link_grasp_center'].t)))

    models = [('current whirl model', args.ours)] + [('candidate', c) for c in args.candidate]
    for name, path in models:
        W = Model(Urdf(path), 'ours')
        XW = W.u.fk({})
        l0 = XW['link_arm_l0'].t
        print('\n## %s: %s' % (name, path))
        print('  base frame: link_lift %s, link_arm_l4 %s, link_arm_l0 %s, link_grasp_center %s' % (
            f3(XW['link_lift'].t), f3(XW['link_arm_l4'].t), f3(l0), f3(XW['link_grasp_center'].t)))
        print('  joints in our link_arm_l0 frame at q = 0: ' + '; '.join('%s %s' % (l, f3(sub(XW[l].t, l0))) for l in
              ['link_wrist_yaw', 'link_wrist_pitch', 'link_gripper', 'link_grasp_center']))
        print('  official (L0B):                          ' + '; '.join('%s %s' % (l, f3((L0B * X[o]).t)) for l, o in
              [('link_wrist_yaw', 'link_wrist_yaw'), ('pitch axis on yaw axis', None), ('link_wrist_roll', 'link_wrist_roll'),
               ('link_grasp_center', 'link_grasp_center')] if o) + '; pitch axis at ' + f3(anc['link_wrist_pitch']))
        print('\n  Containment (containment.py): official parts sampled on their surfaces against the union of our shapes')
        import containment
        containment.run(path)
        report_model(W, name, args.quick)
        pairs = wrist_pairs(W)
        print('\n#### Free yaw intervals per pitch (every roll of the set, arm 0 and 0.52; lift 0.6, clear of the base)')
        free_yaw_map(W, pairs, [-1.57, -1.2, -0.9, -0.62, -0.3, 0.0, 0.2, 0.3, 0.45, 0.56], [0.0, 1.5708, 3.1416, -1.5708], [0.0, 0.52],
                     lift=0.6, step=0.1 if args.quick else 0.05)
        print('\n#### Free yaw intervals per pitch at roll 0 only (arm 0 and 0.52)')
        free_yaw_map(W, pairs, [-0.62, 0.0, 0.3, 0.45], [0.0], [0.0, 0.52], lift=0.3, step=0.05 if args.quick else 0.01)
        print('\n#### Lowest lift with the wrist >= 5 mm from everything (arm 0, roll 0)')
        for y, p in [(0.0, -1.57), (1.5708, -1.57), (0.0, 0.0), (3.0, -0.62)]:
            l = lowest_lift(W, y, p)
            print('  yaw %.2f pitch %.2f: lift >= %s' % (y, p, 'none' if l is None else '%.3f m' % l))
        print('\n#### The project test CommonPosturesAreFreeOfSelfCollision, replicated (all non-adjacent pairs)')
        project_test_replica(W, n=300 if args.quick else 1500)
    if not args.skip_official:
        report_model(O, 'official model (collision meshes; non-convex body mesh by its triangles)', args.quick)
        pairs = wrist_pairs(O)
        arm_links = ('link_arm_l0', 'link_arm_l1', 'link_arm_l2', 'link_arm_l3', 'link_arm_l4', 'link_aruco_top_wrist', 'link_aruco_inner_wrist')
        print('\n#### Official: every wrist link against link_arm_l0 (and the ArUco plates on it) at the stow postures')
        for label, lift, arm, y, p, rl in STOWS:
            r = check(O, O.q(lift, arm, y, p, rl), [pr for pr in pairs if pr[1] in ('link_arm_l0', 'link_aruco_top_wrist', 'link_aruco_inner_wrist')])
            print('  %s: ' % label.split(' (')[0] + '; '.join('%s/%s %+.1f' % (a, b, d * 1e3) for d, a, b, _, _ in r[:12]) + ' (mm; > 50 shown as 50)')
        print('\n#### Official: free yaw intervals per pitch, wrist links against the arm links only (roll 0; arm 0 and 0.52)')
        free_yaw_map(O, [pr for pr in pairs if pr[1] in arm_links], [-0.62, 0.0, 0.3, 0.45], [0.0], [0.0, 0.52], lift=0.6,
                     step=0.05 if args.quick else 0.025)
        print('\n#### Official: the same without the pitch bracket (link_wrist_yaw_bottom), whose box overlaps link_arm_l3/l4 at arm ~0')
        free_yaw_map(O, [pr for pr in pairs if pr[1] in arm_links and pr[0] != 'link_wrist_yaw_bottom'], [-0.62, 0.0, 0.3, 0.45], [0.0], [0.0, 0.52], lift=0.6,
                     step=0.05 if args.quick else 0.025)

if __name__ == '__main__':
    main()
