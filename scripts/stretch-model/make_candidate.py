#!/usr/bin/env python3
"""Writes the proposed stretch.urdf: whirl's model with the wrist joint origins of the official
SE3 dw3 description and collision boxes that contain the official collision meshes (bounds
computed here from the STL files) by a margin. Pure Python; numbers printed for the report."""
import math, os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kin import *

HERE = os.path.dirname(os.path.abspath(__file__))
OURS = os.path.join(HERE, '..', '..', 'assets', 'stretch', 'stretch.urdf')
O = Urdf(os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'stretch_description_SE3_eoa_wrist_dw3_tool_sg3.urdf'), os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'meshes'))
MARGIN = 0.001
X = O.fk({})
L0B = Pose(I3, X['link_arm_l0'].t).inv()
P = {l: L0B * X[l] for l in X}

def verts(link, k=0):
    c = O.links[link][k]
    if c['kind'] == 'box': return box_corners(c['size'], c['X'])
    return [c['X'] * v for v in unique_vertices(read_stl(c['path']))]

def l0b_verts(link, k=0): return [P[link] * v for v in verts(link, k)]

def g(x, nd=5):
    s = ('%.' + str(nd) + 'f') % x
    s = s.rstrip('0').rstrip('.') if '.' in s else s
    return '0' if s in ('-0', '') else s

def rpy_of(R):
    # URDF R = Rz(y) Ry(p) Rx(r)
    p = math.asin(max(-1.0, min(1.0, -R[2][0])))
    if abs(math.cos(p)) > 1e-9:
        r = math.atan2(R[2][1], R[2][2]); y = math.atan2(R[1][0], R[0][0])
    else:
        r = 0.0; y = math.atan2(-R[0][1], R[1][1])
    return r, p, y

def box_xml(comment, centre, size, R=I3, indent='    '):
    r, p, y = rpy_of(R)
    return ('%s<collision>\n%s  <!-- %s -->\n%s  <origin xyz="%s %s %s" rpy="%s %s %s"/>\n'
            '%s  <geometry><box size="%s %s %s"/></geometry>\n%s</collision>\n') % (
        indent, indent, comment, indent, g(centre[0]), g(centre[1]), g(centre[2]), g(r, 6), g(p, 6), g(y, 6),
        indent, g(size[0]), g(size[1]), g(size[2]), indent)

def aabb(points, margin=MARGIN, lo_override=None, hi_override=None):
    lo, hi = bounds(points)
    lo = [x - margin for x in lo]; hi = [x + margin for x in hi]
    for i, v in (lo_override or {}).items(): lo[i] = v
    for i, v in (hi_override or {}).items(): hi[i] = v
    c = tuple((a + b) / 2 for a, b in zip(lo, hi)); s = tuple(b - a for a, b in zip(lo, hi))
    return c, s, lo, hi

def shift(points, o): return [sub(p, o) for p in points]

# ---- official anchor points (L0B) -----------------------------------------------------------
yaw = P['link_wrist_yaw'].t                                    # (0.083, 0, -0.03075)
pitch_axis_pt = (yaw[0], yaw[1], P['link_wrist_pitch'].t[2])    # pitch axis meets the yaw axis
roll = P['link_wrist_roll'].t
grasp = P['link_grasp_center'].t
print('official yaw joint (L0B)', yaw, '\npitch axis on yaw axis', pitch_axis_pt, '\nroll joint', roll, '\ngrasp', grasp)
J_YAW = yaw
J_PITCH = sub(pitch_axis_pt, yaw)
J_ROLL = (0.0, roll[1] - pitch_axis_pt[1], roll[2] - pitch_axis_pt[2])   # drops 0.1 mm of x (see report)
J_GRASP = (0.0, grasp[1] - roll[1], 0.0)
print('our joint origins: yaw', J_YAW, 'pitch', J_PITCH, 'roll', J_ROLL, 'grasp', J_GRASP)
our_roll = add(add(J_YAW, J_PITCH), J_ROLL)

import xml.etree.ElementTree as _ET
_ROOT = _ET.parse(O.path).getroot()

def visual_tris(link):
    for l in _ROOT.findall('link'):
        if l.get('name') == link:
            v = l.find('visual'); gm = v.find('geometry')[0]
            sc = float((gm.get('scale') or '1 1 1').split()[0])
            tris = read_stl(os.path.join(os.environ.get('WHIRL_OFFICIAL_STRETCH', os.path.join(HERE, 'official')), 'meshes', os.path.basename(gm.get('filename'))))
            return [tuple(scl(sc, p) for p in t) for t in tris]
    raise KeyError(link)

def collision_tris(link):
    c = O.links[link][0]
    if c['kind'] == 'box':
        v = box_corners(c['size'], c['X'])
        return [(v[0], v[1], v[2]), (v[5], v[6], v[7]), (v[0], v[3], v[5]), (v[2], v[4], v[7])]  # covers all 8 corners
    return [tuple(c['X'] * p for p in t) for t in read_stl(c['path'])]

def tris_in(link, frame_origin, which=('collision', 'visual')):
    """Triangles of an official link's meshes, in L0B at q = 0, relative to frame_origin."""
    out = []
    for w in which:
        for t in (collision_tris(link) if w == 'collision' else visual_tris(link)):
            out.append(tuple(sub(P[link] * p, frame_origin) for p in t))
    return out

def band_points(tris, axis, lo, hi):
    """Points whose convex hull contains the part of the triangles with lo <= p[axis] <= hi."""
    pts = []
    for t in tris:
        cand = list(t)
        for i in range(3):
            a, b = t[i], t[(i + 1) % 3]
            for c in (lo, hi):
                if (a[axis] - c) * (b[axis] - c) < 0:
                    s = (c - a[axis]) / (b[axis] - a[axis])
                    cand.append(add(a, scl(s, sub(b, a))))
        pts += [p for p in cand if lo - 1e-9 <= p[axis] <= hi + 1e-9]
    return pts

def cell_points(tris, cell):
    """Points whose convex hull contains the part of the triangles inside cell = {axis: (lo, hi)}."""
    pts = [tuple(t) for t in tris]
    polys = [list(t) for t in tris]
    for axis, (lo, hi) in cell.items():
        nxt = []
        for poly in polys:
            for c, keep_above in ((lo, True), (hi, False)):
                if not poly: break
                res = []
                for i in range(len(poly)):
                    a, b = poly[i], poly[(i + 1) % len(poly)]
                    ina = (a[axis] >= c - 1e-12) if keep_above else (a[axis] <= c + 1e-12)
                    inb = (b[axis] >= c - 1e-12) if keep_above else (b[axis] <= c + 1e-12)
                    if ina: res.append(a)
                    if ina != inb:
                        s_ = (c - a[axis]) / (b[axis] - a[axis]); res.append(add(a, scl(s_, sub(b, a))))
                poly = res
            if poly: nxt.append(poly)
        polys = nxt
    return [p for poly in polys for p in poly]

def from_lohi(lo, hi):
    return tuple((a + b) / 2 for a, b in zip(lo, hi)), tuple(b - a for a, b in zip(lo, hi))

def box_lohi(comment, lo, hi):
    c, s = from_lohi(lo, hi)
    return box_xml(comment, c, s)

def cyl_xml(comment, centre, radius, length, rpy_=(0.0, math.pi / 2, 0.0), indent='    '):
    return ('%s<collision>\n%s  <!-- %s -->\n%s  <origin xyz="%s %s %s" rpy="%s %s %s"/>\n'
            '%s  <geometry><cylinder radius="%s" length="%s"/></geometry>\n%s</collision>\n') % (
        indent, indent, comment, indent, g(centre[0]), g(centre[1]), g(centre[2]), g(rpy_[0], 6), g(rpy_[1], 6), g(rpy_[2], 6),
        indent, g(radius), g(length), indent)

def fmt_lohi(lo, hi): return 'x %s .. %s, y %s .. %s, z %s .. %s' % tuple(g(v, 4) for v in (lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]))

def grow(lo, hi, m=MARGIN): return [x - m for x in lo], [x + m for x in hi]

REPORT = []

def build(variant):
    out = {}
    M = MARGIN
    # ---------------- link_arm_l0 ----------------
    l0 = sum((tris_in(n, (0, 0, 0), ('collision',)) for n in ('link_arm_l0', 'link_aruco_top_wrist', 'link_aruco_inner_wrist')), [])
    lo0, hi0 = grow(*bounds([p for t in l0 for p in t]))
    l1_end = min(p[1] for t in tris_in('link_arm_l1', (0, 0, 0), ('collision',)) for p in t)
    tube_lo = (-0.0325, l1_end - M, -0.0325); tube_hi = (0.0325, 0.54, 0.0325)
    end_boxes = [box_lohi('The tube end and wrist mount: official link_arm_l0_collision.STL and its two ArUco plates, +1 mm: %s.' % fmt_lohi(lo0, hi0), lo0, hi0)]
    if variant.get('l0_real'):
        # the official box is the bounding box of the end; the real end (visual mesh) is a cap across the
        # tube, a full-height plate on the +x side and a low mount around the yaw motor
        l0v = sum((tris_in(n, (0, 0, 0), ('visual',)) for n in ('link_arm_l0', 'link_aruco_top_wrist', 'link_aruco_inner_wrist')), [])
        cx = variant.get('l0_x_cuts', (0.030, 0.0705))
        end_boxes = []
        for label, cell in (('end cap across the tube (x <= %s, y <= 0; the tube itself is inside the box above)' % g(cx[0], 4), {0: (-1.0, cx[0]), 1: (-1.0, 0.0)}),
                            ('full-height plate on the +x side (%s <= x <= %s)' % (g(cx[0], 4), g(cx[1], 4)), {0: (cx[0], cx[1]), 1: (-1.0, 0.05)}),
                            ('low mount around the yaw motor (x >= %s)' % g(cx[1], 4), {0: (cx[1], 1.0), 1: (-1.0, 0.05)})):
            pts = cell_points(l0v, cell)
            lo, hi = grow(*bounds(pts))
            end_boxes.append(box_lohi('Tube end and wrist mount on the real part (official link_arm_l0.STL visual mesh and ArUco plates, '
                                      '+1 mm), %s: %s.' % (label, fmt_lohi(lo, hi)), lo, hi))
            REPORT.append(('link_arm_l0 ' + label.split(' (')[0], lo, hi))
    out['link_arm_l0'] = [
        box_lohi('The four inner tubes as one box, 0.52 m of travel plus 0.02 m inside the outer tube at full '
                 'extension: it covers the tubes at every extension (at small extensions it also covers space behind '
                 'the outer tube, a conservative simplification). It starts %s m beyond this frame, at the end of the '
                 'official link_arm_l1 at arm 0; its 0.065 m section contains the real (visual) tubes, up to 0.0594 m.' % g(-(l1_end - M), 4),
                 tube_lo, tube_hi)] + end_boxes
    REPORT.append(('link_arm_l0 tubes', tube_lo, tube_hi)); REPORT.append(('link_arm_l0 end', lo0, hi0))
    # ---------------- link_wrist_yaw ----------------
    ym = tris_in('link_wrist_yaw', yaw)
    lo1, hi1 = grow(*bounds([p for t in ym for p in t]))
    yb_c = tris_in('link_wrist_yaw_bottom', yaw, ('collision',)); yb_v = tris_in('link_wrist_yaw_bottom', yaw, ('visual',))
    top_c = max(p[2] for t in yb_c for p in t)
    boxes = [box_lohi('Yaw motor: official link_wrist_yaw_collision.STL (= its visual mesh) +1 mm: %s.' % fmt_lohi(lo1, hi1), lo1, hi1)]
    xs = variant.get('bracket_x_cuts', (-0.020, -0.012))
    cells = [('pitch servo and bracket under the tube: official link_DW3_wrist_yaw_bottom_collision.STL and the visual mesh '
              '(x <= %s; the inner face is the official box\'s, x = -0.021, without margin)' % g(xs[0], 4), {0: (-1.0, xs[0])}, True),
             ('bracket side plate beside the pitch housing: visual mesh (%s <= x <= %s)' % (g(xs[0], 4), g(xs[1], 4)), {0: (xs[0], xs[1])}, False),
             ('bracket top plate over the pitch axis: visual mesh (x >= %s)' % g(xs[1], 4), {0: (xs[1], 1.0)}, False)]
    yb_boxes = []
    for label, cell, with_col in cells:
        pts = cell_points(yb_v, cell) + (cell_points(yb_c, cell) if with_col else [])
        lo, hi = grow(*bounds(pts))
        if with_col and variant.get('bracket_inner_exact', True):
            hi[0] = max(p[0] for t in yb_c for p in t)          # the official box's inner face (x = -0.021), no margin
        if with_col: hi[2] = top_c + M
        else: hi[2] = min(hi[2], top_c + M)
        boxes.append(box_lohi('%s, +1 mm, top at the official collision box\'s (0.003 m below the joint plane): %s.' % (label, fmt_lohi(lo, hi)), lo, hi))
        yb_boxes.append((lo, hi))
        REPORT.append(('link_wrist_yaw ' + label.split(':')[0], lo, hi))
    out['link_wrist_yaw'] = boxes
    lo2 = [min(b[0][i] for b in yb_boxes) for i in range(3)]; hi2 = [max(b[1][i] for b in yb_boxes) for i in range(3)]
    REPORT.append(('link_wrist_yaw motor', lo1, hi1))
    # ---------------- link_arm_l4 ----------------
    l4 = tris_in('link_arm_l4', (0, 0, 0), ('collision',))
    lo4, hi4 = bounds([p for t in l4 for p in t])
    yr = variant.get('l4_split_y', 0.0925)
    ring_lo = (-0.0375, lo4[1], yaw[2] + hi2[2] + variant.get('ring_gap', 0.00525)); ring_hi = (0.0375, yr, 0.0375)
    main_lo = (-0.0375, yr, -0.0375); main_hi = (0.0375, hi4[1], 0.0375)
    out['link_arm_l4'] = [
        box_lohi('Outer tube, the %s m next to its open end, which ends %s m behind link_arm_l0\'s origin at arm 0 (official '
                 'link_arm_l4_collision.STL). Its bottom is raised to %s so that it stays 5 mm above the pitch bracket that '
                 'passes under it (on the robot 1-2 mm); the real tube below that is inside link_arm_l0\'s box for arm '
                 '<= %s m.' % (g(yr - lo4[1], 4), g(lo4[1], 5), g(ring_lo[2], 5), g(0.54 - yr, 4)), ring_lo, ring_hi),
        box_lohi('The rest of the outer tube: official link_arm_l4_collision.STL up to its far end (section 0.075 as published, '
                 'official 0.0754).', main_lo, main_hi)]
    REPORT.append(('link_arm_l4 ring', ring_lo, ring_hi)); REPORT.append(('link_arm_l4 main', main_lo, main_hi))
    # ---------------- link_wrist_pitch ----------------
    pc = tris_in('link_wrist_pitch', pitch_axis_pt, ('collision',)); pvv = tris_in('link_wrist_pitch', pitch_axis_pt, ('visual',))
    upper = band_points(pvv, 2, 0.0, 1.0)
    r_up = max(math.hypot(p[1], p[2]) for p in upper) + 0.0005
    xs_up = [p[0] for p in upper] + [p[0] for t in pc for p in t]
    cyl_x0, cyl_x1 = min(xs_up) - M, max(xs_up) + M
    lower = band_points(pvv, 2, -1.0, 0.0)
    lol, hil = bounds(lower)
    lol, hil = grow(lol, hil)
    col_lo, col_hi = bounds([p for t in pc for p in t])
    lol[2] = min(lol[2], col_lo[2] - M); hil[2] = 0.0
    lol[0] = min(lol[0], col_lo[0] - M); hil[0] = max(hil[0], col_hi[0] + M)
    out['link_wrist_pitch'] = [
        cyl_xml('Upper half of the pitch housing, a cylinder about the pitch axis on the real part (visual mesh, radius 0.0230): '
                'radius %s, x %s .. %s.' % (g(r_up, 4), g(cyl_x0, 4), g(cyl_x1, 4)), ((cyl_x0 + cyl_x1) / 2, 0.0, 0.0), r_up, cyl_x1 - cyl_x0),
        box_lohi('Lower part of the pitch housing, below the pitch axis: the visual mesh +1 mm, down to the official collision '
                 'box\'s bottom: %s.' % fmt_lohi(lol, hil), lol, hil)]
    REPORT.append(('link_wrist_pitch cylinder r=%.4f' % r_up, (cyl_x0, -r_up, -r_up), (cyl_x1, r_up, r_up))); REPORT.append(('link_wrist_pitch lower', lol, hil))
    # ---------------- link_gripper ----------------
    rl = tris_in('link_wrist_roll', roll)
    lor, hir = grow(*bounds([p for t in rl for p in t]))
    body = tris_in('link_gripper_s3_body', roll) + tris_in('gripper_camera_link', roll, ('collision',)) + \
           tris_in('gripper_camera_link', roll, ('visual',)) + tris_in('link_aruco_d405', roll, ('collision',))
    # the roll stage is a disc about the roll axis (official box 0.04 x 0.0095 x 0.04 around it)
    rr = max(math.hypot(p[0], p[2]) for t in tris_in('link_wrist_roll', roll, ('visual',)) for p in t) + variant.get('roll_r_margin', 0.0005)
    y0, y1 = lor[1], hir[1]
    boxes = [cyl_xml('Roll stage, a disc about the roll axis: official link_DW3_wrist_roll.STL (radius %s), +0.5 mm in '
                     'radius and +1 mm in length; the official collision box (%s) is the square around it.' % (
                         g(rr - 0.0005, 4), fmt_lohi(grow(lor, hir, -M)[0], grow(lor, hir, -M)[1])),
                     (0.0, (y0 + y1) / 2, 0.0), rr, y1 - y0, (math.pi / 2, 0.0, 0.0))]
    REPORT.append(('link_gripper roll cylinder r=%.4f' % rr, (-rr, y0, -rr), (rr, y1, rr)))
    if variant.get('disc_on_pitch', True):
        # the disc is symmetric about the roll axis: the same volume at every roll, so it can belong to
        # link_wrist_pitch (placed at the roll joint), which is adjacent to link_wrist_yaw and link_gripper
        disc = boxes.pop(0)
        disc = disc.replace('<!-- Roll stage, a disc', '<!-- Roll stage (on this link because it is symmetric about the roll axis), a disc')
        disc = disc.replace('<origin xyz="0 %s 0"' % g((y0 + y1) / 2), '<origin xyz="0 %s %s"' % (g(J_ROLL[1] + (y0 + y1) / 2), g(J_ROLL[2])))
        out['link_wrist_pitch'].append(disc)
    ycut = variant.get('top_y_cut', -0.0513)
    yback = max(p[1] for t in tris_in('link_gripper_s3_body', roll, ('collision',)) for p in t)   # -0.0254
    bands = [('below the core', {2: (-1.0, -0.0225 - 1e-6)}), ('core', {2: (-0.0225, 0.0225), 1: (-1.0, yback)}),
             ('flange next to the roll stage (visual mesh)', {2: (-0.0225, 0.0225), 1: (yback + 1e-6, 1.0)}),
             ('camera mount and D405 on top, front part', {2: (0.0225 + 1e-6, 1.0), 1: (-1.0, ycut)})]
    # behind the camera the collision mesh's back face slopes down to the core (a staircase of boxes)
    cuts = variant.get('top_y_steps', (ycut, -0.0475, -0.044, -0.040, -0.0365, -0.0333, 1.0))
    for a_, b_ in zip(cuts[:-1], cuts[1:]):
        bands.append(('camera mount, sloping back, y %s .. %s' % (g(a_, 4), g(min(b_, 0.0), 4)), {2: (0.0225 + 1e-6, 1.0), 1: (a_, b_)}))
    for name, cell in bands:
        pts = cell_points(body, cell)
        if not pts: continue
        lo, hi = grow(*bounds(pts))
        boxes.append(box_lohi('Gripper body, %s: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box '
                              'and visual, ArUco, +1 mm: %s.' % (name, fmt_lohi(lo, hi)), lo, hi))
        REPORT.append(('link_gripper ' + name, lo, hi))
    out['link_gripper'] = boxes
    # ---------------- fingers ----------------
    if variant.get('fingers_open'):
        th_open = variant.get('finger_open_rad', 0.275)     # 0.09 m between the fingertips (stretch_body SG3 open_aperture_m)
        for side in ('left', 'right'):
            our_f = (0.05 if side == 'left' else -0.05, -0.074, 0.0)
            boxes = []
            for ln, what in (('link_gripper_finger_' + side, 'finger'), ('link_gripper_fingertip_' + side, 'fingertip')):
                loc = [p for t in collision_tris(ln) + visual_tris(ln) for p in t]
                pts = []
                for k in range(6):
                    th = th_open * k / 5
                    Xo = O.fk({'joint_gripper_finger_left': th, 'joint_gripper_finger_right': th})
                    Pk = L0B * Xo[ln]
                    pts += [sub(sub(Pk * p, roll), our_f) for p in loc]
                lo, hi = grow(*bounds(pts))
                boxes.append(box_lohi('Official link_SG3_gripper_%s_%s, collision and visual meshes, swept from closed to open '
                                      '(finger joints 0 .. %s rad: 0.09 m between the fingertips), +1 mm: %s.' % (what, side, g(th_open, 3), fmt_lohi(lo, hi)), lo, hi))
            out['link_gripper_finger_' + side] = boxes
        return out
    for side in ('left', 'right'):
        boxes = []
        our_f = (0.05 if side == 'left' else -0.05, -0.074, 0.0)
        for ln, what in (('link_gripper_finger_' + side, 'finger'), ('link_gripper_fingertip_' + side, 'fingertip')):
            loc = [p for t in collision_tris(ln) + visual_tris(ln) for p in t]
            lo, hi = grow(*bounds(loc))
            cl, sz = from_lohi(lo, hi)
            cw = sub(sub(P[ln] * cl, roll), our_f)
            boxes.append(box_xml('Official link_SG3_gripper_%s_%s: collision and visual meshes +1 mm, a box in that link\'s frame '
                                 '(fingers as in the official description, closed).' % (what, side), cw, sz, P[ln].R))
        out['link_gripper_finger_' + side] = boxes
    return out

def write(path, variant):
    shapes = build(variant)
    src = open(OURS).read()
    head = src[:src.index('  <link name="link_arm_l4">')]
    tail = src[src.index('  <link name="link_grasp_center"/>'):]
    mid = open(OURS).read()[src.index('  <link name="link_arm_l4">'):src.index('  <link name="link_grasp_center"/>')]
    # replace every <link name=...>...</link> collision content for the links we rebuild
    import re
    def repl_link(text, name, colls):
        pat = re.compile(r'(  <link name="%s">\n)(.*?)(  </link>\n)' % re.escape(name), re.S)
        m = pat.search(text)
        assert m, name
        return text[:m.start()] + m.group(1) + ''.join(colls) + m.group(3) + text[m.end():]
    for name, colls in shapes.items(): mid = repl_link(mid, name, colls)
    head = head.replace('<geometry><box size="0.038 0.10 1.285"/></geometry>', '<geometry><box size="0.04 0.04 1.285"/></geometry>')
    head = head.replace('<!-- 0.065 .. 1.35 m above the floor: z 0.0366 .. 1.3216 in this frame -->',
                        '<!-- 0.065 .. 1.35 m above the floor: z 0.0366 .. 1.3216 in this frame; 0.038 x 0.038 m in section\n'
                        '           (official link_mast_collision.STL, +1 mm) -->')
    def repl_origin(text, joint, xyz, comment):
        pat = re.compile(r'(  <joint name="%s" type="[a-z]+">\n)(.*?)(    <origin xyz=")[^"]*(" rpy="0 0 0"/>\n)' % re.escape(joint), re.S)
        m = pat.search(text)
        assert m, joint
        body = m.group(2)
        body = re.sub(r'    <!--.*?-->\n', '', body, flags=re.S)
        return text[:m.start()] + m.group(1) + '    <!-- %s -->\n' % comment + body + m.group(3) + ' '.join(g(v, 6) for v in xyz) + m.group(4) + text[m.end():]
    if variant.get('keep_joints'):
        src2 = head + mid + tail
        open(path, 'w').write(src2.replace('<robot name="stretch">', '<robot name="stretch">\n  <!-- VARIANT A: whirl\'s joint origins kept, shapes of the proposal (not for use) -->'))
        print('wrote', path); return
    mid = repl_origin(mid, 'joint_wrist_yaw', J_YAW, 'Official joint_wrist_yaw origin (0.083, -0.03075, 0) in link_arm_l0, whose y is up and z '
                      'along the arm: 0.083 m to +x and 0.03075 m below the tube centre, in the plane of this frame.')
    mid = repl_origin(mid, 'joint_wrist_pitch', J_PITCH, 'Official joint_wrist_pitch origin (0, -0.019455, -0.0305): 0.0305 m below the yaw '
                      'joint; the 0.019455 m lies along the pitch axis (-x) and is dropped: this frame is where the pitch axis '
                      'meets the yaw axis.')
    mid = repl_origin(mid, 'joint_wrist_roll', J_ROLL, 'Official joint_wrist_roll origin (-0.018859, -0.024, 0.01955) in the pitch frame: '
                      '0.018859 m out along the pointing axis and 0.024 m below the pitch axis (0.1 mm along x dropped).')
    src2 = head + mid + tail
    rep = [
        ('''                      over the +x side of the arm, which is why the yaw axis sits 0.083 m to +x).''',
         '''                      over the +x side of the arm, which is why the yaw axis sits 0.083 m to +x;
                      the wrist hangs below the arm: the yaw joint is 0.03075 m below the tube
                      centre, the pitch axis 0.061 m and the roll axis 0.085 m).'''),
        ('''  <!-- link_arm_l0's frame is at the centre of the innermost tube's end. -->''',
         '''  <!-- link_arm_l0's frame is at the centre of the innermost tube's end (the official link_arm_l0
       origin; the end cap and wrist mount reach 0.0253 m beyond it). -->'''),
        ('''  <!-- The gripper body, from the roll joint outwards: 0.074 m along the pointing axis, 0.138 m
       across the fingers (x), 0.098 m high. -->''',
         '''  <!-- The gripper (official SG3 on the dw3 roll stage), from the roll joint outwards: the body is
       0.074 m across the fingers (x), 0.098 m long (0.025 .. 0.123 m from the roll joint) and
       0.138 m high (z -0.047 .. 0.092, the D405 camera on top). -->'''),
        ('''  <!-- G: 0.23 m from the roll joint along the pointing axis; parallel to link_gripper (the''',
         '''  <!-- G: 0.251 m from the roll joint along the pointing axis (official: 0.23 m from
       link_gripper_s3_body, 0.021 m beyond the roll joint); parallel to link_gripper (the'''),
    ]
    if variant.get('fingers_open'):
        rep.append(('''  <!-- Fingers 0.19 m long from the body's front face, fixed open (0.08 m between them): the
       closed fingers lie inside this envelope. Left is +x: the gripper's left when it points
       along -y with z up. -->''',
                    '''  <!-- Fingers fixed: each finger's boxes cover the official finger and fingertip swept from
       closed (fingertips touching, the official description's pose) to open (0.09 m between
       the fingertips, stretch_body SG3 open_aperture_m). The link frames are unchanged (0.05 m
       to each side, 0.074 m out). Left is +x: the gripper's left when it points along -y with
       z up. -->'''))
    else:
        rep.append(('''  <!-- Fingers 0.19 m long from the body's front face, fixed open (0.08 m between them): the
       closed fingers lie inside this envelope. Left is +x: the gripper's left when it points
       along -y with z up. -->''',
                    '''  <!-- Fingers fixed closed, as in the official description (fingertips touching, 0.259 m from
       the roll joint); the link frames are unchanged (0.05 m to each side, 0.074 m out), the
       boxes are the official finger and fingertip in their own frames. Left is +x: the
       gripper's left when it points along -y with z up. -->'''))
    for a, b in rep:
        assert a in (head + mid + tail), a
        head, mid, tail = head.replace(a, b), mid.replace(a, b), tail.replace(a, b)
    # grasp centre: 0.23 m from link_gripper_s3_body, which is 0.021 m beyond the roll joint
    src2 = src2.replace('<origin xyz="0 -0.23 0" rpy="0 0 0"/>', '<origin xyz="0 %s 0" rpy="0 0 0"/>' % g(J_GRASP[1], 5))
    open(path, 'w').write(src2)
    print('wrote', path)

if __name__ == '__main__':
    variant = {'fingers_open': True}
    for a in sys.argv[2:]:
        k, _, v = a.partition('=')
        variant[k] = (v != '0')
    write(sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, 'stretch.urdf'), variant)
