"""Pure-Python kinematics, URDF and STL reading, and convex-shape distance (GJK) / SAT depth."""
import math, struct, os
import xml.etree.ElementTree as ET

# ---------------- linear algebra (3-vectors as tuples, 3x3 as tuple of rows) -------------
def add(a, b): return (a[0]+b[0], a[1]+b[1], a[2]+b[2])
def sub(a, b): return (a[0]-b[0], a[1]-b[1], a[2]-b[2])
def scl(s, a): return (s*a[0], s*a[1], s*a[2])
def dot(a, b): return a[0]*b[0]+a[1]*b[1]+a[2]*b[2]
def cross(a, b): return (a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0])
def norm(a): return math.sqrt(dot(a, a))
def mv(R, v): return (dot(R[0], v), dot(R[1], v), dot(R[2], v))
def mT(R): return tuple(tuple(R[j][i] for j in range(3)) for i in range(3))
def mm(A, B):
    BT = mT(B)
    return tuple(tuple(dot(A[i], BT[j]) for j in range(3)) for i in range(3))
I3 = ((1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0))
def Rx(a): c, s = math.cos(a), math.sin(a); return ((1, 0, 0), (0, c, -s), (0, s, c))
def Ry(a): c, s = math.cos(a), math.sin(a); return ((c, 0, s), (0, 1, 0), (-s, 0, c))
def Rz(a): c, s = math.cos(a), math.sin(a); return ((c, -s, 0), (s, c, 0), (0, 0, 1))
def rpy(r, p, y): return mm(Rz(y), mm(Ry(p), Rx(r)))   # URDF convention
def axis_angle(u, a):
    u = scl(1.0/norm(u), u); c, s = math.cos(a), math.sin(a); C = 1-c; x, y, z = u
    return ((c+x*x*C, x*y*C-z*s, x*z*C+y*s), (y*x*C+z*s, c+y*y*C, y*z*C-x*s), (z*x*C-y*s, z*y*C+x*s, c+z*z*C))

class Pose:
    def __init__(self, R=I3, t=(0.0, 0.0, 0.0)): self.R, self.t = R, t
    def __mul__(self, o):
        if isinstance(o, Pose): return Pose(mm(self.R, o.R), add(mv(self.R, o.t), self.t))
        return add(mv(self.R, o), self.t)
    def inv(self):
        RT = mT(self.R); return Pose(RT, scl(-1, mv(RT, self.t)))

# ---------------- STL ------------------------------------------------------------------------
def read_stl(path):
    """Triangles [(v0,v1,v2)] of a binary or ASCII STL."""
    d = open(path, 'rb').read()
    if len(d) == 0: raise ValueError('empty file (absent from the mirror): ' + path)
    if d[:7] == b'version': raise ValueError('Git LFS pointer, not a mesh: ' + path)
    if len(d) >= 84:
        n = struct.unpack('<I', d[80:84])[0]
        if 84 + 50*n == len(d):
            tris = []
            for i in range(n):
                f = struct.unpack('<12f', d[84+50*i:84+50*i+48])
                tris.append((f[3:6], f[6:9], f[9:12]))
            return tris
    txt = d.decode('ascii', 'replace').split()
    vs = [tuple(float(x) for x in txt[i+1:i+4]) for i, w in enumerate(txt) if w == 'vertex']
    return [tuple(vs[i:i+3]) for i in range(0, len(vs), 3)]

def unique_vertices(tris, nd=7):
    seen = {}
    for t in tris:
        for v in t: seen[tuple(round(c, nd) for c in v)] = v
    return list(seen.values())

def bounds(vs):
    return (tuple(min(v[i] for v in vs) for i in range(3)), tuple(max(v[i] for v in vs) for i in range(3)))

def is_convex(tris, vs, tol=1e-6):
    """Every vertex on the inner side of every (non-degenerate) triangle's plane."""
    worst = 0.0
    for a, b, c in tris:
        n = cross(sub(b, a), sub(c, a)); L = norm(n)
        if L < 1e-12: continue
        n = scl(1/L, n)
        worst = max(worst, max(dot(n, sub(v, a)) for v in vs))
    return worst <= tol, worst

def is_aabb_box(vs, tol=1e-6):
    lo, hi = bounds(vs)
    return len(vs) == 8 and all(all(abs(v[i]-lo[i]) < tol or abs(v[i]-hi[i]) < tol for i in range(3)) for v in vs)

# ---------------- URDF -----------------------------------------------------------------------
def _origin(el):
    o = el.find('origin') if el is not None else None
    if o is None: return Pose()
    xyz = tuple(float(x) for x in o.get('xyz', '0 0 0').split())
    r = tuple(float(x) for x in o.get('rpy', '0 0 0').split())
    return Pose(rpy(*r), xyz)

class Urdf:
    def __init__(self, path, mesh_dir=None):
        self.path = path
        root = ET.parse(path).getroot()
        self.links, self.joints, self.link_order = {}, {}, []
        for l in root.findall('link'):
            cols = []
            for c in l.findall('collision'):
                g = c.find('geometry')[0]
                d = {'X': _origin(c), 'kind': g.tag}
                if g.tag == 'box': d['size'] = tuple(float(x) for x in g.get('size').split())
                elif g.tag == 'cylinder': d['radius'], d['length'] = float(g.get('radius')), float(g.get('length'))
                elif g.tag == 'sphere': d['radius'] = float(g.get('radius'))
                elif g.tag == 'mesh':
                    fn = g.get('filename'); d['filename'] = fn
                    d['scale'] = tuple(float(x) for x in g.get('scale', '1 1 1').split())
                    d['path'] = os.path.join(mesh_dir or os.path.dirname(path), os.path.basename(fn))
                cols.append(d)
            self.links[l.get('name')] = cols
            self.link_order.append(l.get('name'))
        for j in root.findall('joint'):
            ax = j.find('axis'); lim = j.find('limit')
            self.joints[j.get('name')] = {
                'name': j.get('name'), 'type': j.get('type'), 'parent': j.find('parent').get('link'),
                'child': j.find('child').get('link'), 'X': _origin(j),
                'axis': tuple(float(x) for x in (ax.get('xyz') if ax is not None else '1 0 0').split()),
                'lower': float(lim.get('lower')) if lim is not None and lim.get('lower') else None,
                'upper': float(lim.get('upper')) if lim is not None and lim.get('upper') else None}
        self.parent_joint = {j['child']: j for j in self.joints.values()}
        kids = set(self.parent_joint)
        self.root = [l for l in self.link_order if l not in kids][0]

    def fk(self, q):
        """Poses of every link in the root frame; q maps joint name -> value (missing: 0)."""
        X = {self.root: Pose()}
        todo = [self.root]
        children = {}
        for j in self.joints.values(): children.setdefault(j['parent'], []).append(j)
        while todo:
            p = todo.pop()
            for j in children.get(p, []):
                v = q.get(j['name'], 0.0)
                if j['type'] in ('revolute', 'continuous'): M = Pose(axis_angle(j['axis'], v))
                elif j['type'] == 'prismatic': M = Pose(I3, scl(v, j['axis']))
                else: M = Pose()
                X[j['child']] = X[p] * j['X'] * M
                todo.append(j['child'])
        return X

    def adjacent(self, a, b):
        """The project's rule (twin/src/robot_model.cc): parent/child, or two fixed children of one parent."""
        if a == b: return True
        ja, jb = self.parent_joint.get(a), self.parent_joint.get(b)
        if ja and ja['parent'] == b: return True
        if jb and jb['parent'] == a: return True
        if ja and jb and ja['type'] == 'fixed' and jb['type'] == 'fixed' and ja['parent'] == jb['parent']: return True
        return False

# ---------------- convex shapes --------------------------------------------------------------
def box_corners(size, X=Pose()):
    hx, hy, hz = size[0]/2, size[1]/2, size[2]/2
    return [X * (sx*hx, sy*hy, sz*hz) for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]

class Convex:
    """A convex shape in its link frame: a vertex set (the convex hull of the vertices), with face
    normals and edge directions for the separating-axis depth; spheres and cylinders are exact in
    the support function and are treated as polytopes circumscribing them for SAT."""
    def __init__(self, name, verts, normals, edges, sphere=None):
        self.name, self.verts, self.normals, self.edges, self.sphere = name, verts, normals, edges, sphere
    def placed(self, X):
        return Convex(self.name, [X * v for v in self.verts], [mv(X.R, n) for n in self.normals],
                      [mv(X.R, e) for e in self.edges], None if self.sphere is None else (X * self.sphere[0], self.sphere[1]))
    def support(self, d):
        if self.sphere is not None:
            L = norm(d); return add(self.sphere[0], scl(self.sphere[1]/L, d)) if L > 0 else self.sphere[0]
        best, bv = -1e300, None
        for v in self.verts:
            s = d[0]*v[0]+d[1]*v[1]+d[2]*v[2]
            if s > best: best, bv = s, v
        return bv

def convex_from_box(name, size, X):
    return Convex(name, box_corners(size, X), [X.R[0] and mT(X.R)[i] for i in range(3)], [mT(X.R)[i] for i in range(3)])

def _dedupe_dirs(ds, tol=1e-6):
    out = []
    for d in ds:
        L = norm(d)
        if L < 1e-12: continue
        d = scl(1/L, d)
        if not any(abs(abs(dot(d, e)) - 1) < tol for e in out): out.append(d)
    return out

def convex_from_mesh(name, tris, X, scale=(1, 1, 1)):
    tris = [tuple(X * (v[0]*scale[0], v[1]*scale[1], v[2]*scale[2]) for v in t) for t in tris]
    vs = unique_vertices(tris)
    normals = _dedupe_dirs([cross(sub(b, a), sub(c, a)) for a, b, c in tris])
    edges = _dedupe_dirs([sub(t[(k+1) % 3], t[k]) for t in tris for k in range(3)])
    return Convex(name, vs, normals, edges)

def convex_from_cylinder(name, r, L, X, n=32):
    rr = r / math.cos(math.pi/n)       # circumscribed prism: contains the cylinder
    vs = [X * (rr*math.cos(2*math.pi*(k+0.5)/n), rr*math.sin(2*math.pi*(k+0.5)/n), s*L/2) for k in range(n) for s in (-1, 1)]
    normals = [mv(X.R, (math.cos(2*math.pi*k/n), math.sin(2*math.pi*k/n), 0)) for k in range(n)] + [mv(X.R, (0, 0, 1))]
    edges = [mv(X.R, (0, 0, 1))] + [mv(X.R, (-math.sin(2*math.pi*(k+0.5)/n + math.pi/n), math.cos(2*math.pi*(k+0.5)/n + math.pi/n), 0)) for k in range(n)]
    return Convex(name, vs, _dedupe_dirs(normals), _dedupe_dirs(edges))

def convex_from_sphere(name, r, X):
    c = convex_from_box(name, (2*r, 2*r, 2*r), X)   # the cube around it, for SAT only
    c.sphere = (X.t, r)
    return c

# ---------------- GJK distance --------------------------------------------------------------
def _closest_on_simplex(W):
    """Min-norm point of the convex hull of W (<=4 points): tries every face of the simplex."""
    best = None
    n = len(W)
    for mask in range(1, 1 << n):
        S = [W[i] for i in range(n) if mask >> i & 1]
        k = len(S)
        if k == 1: lam = [1.0]
        else:
            # minimise |S0 + sum_i mu_i (Si - S0)|^2 -> normal equations
            D = [sub(S[i], S[0]) for i in range(1, k)]
            A = [[dot(D[i], D[j]) for j in range(k-1)] for i in range(k-1)]
            b = [-dot(D[i], S[0]) for i in range(k-1)]
            mu = _solve(A, b)
            if mu is None: continue
            lam = [1 - sum(mu)] + mu
        if min(lam) < -1e-12: continue
        p = (0.0, 0.0, 0.0)
        for l, s in zip(lam, S): p = add(p, scl(l, s))
        d2 = dot(p, p)
        if best is None or d2 < best[0] - 1e-18: best = (d2, p, S)
    return best[1], best[2]

def _solve(A, b):
    n = len(b); M = [A[i][:] + [b[i]] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        if abs(M[p][c]) < 1e-18: return None
        M[c], M[p] = M[p], M[c]
        for r in range(n):
            if r != c:
                f = M[r][c] / M[c][c]
                M[r] = [M[r][k] - f*M[c][k] for k in range(n+1)]
    return [M[i][n] / M[i][i] for i in range(n)]

def gjk_distance(A, B, tol=1e-9, it=100):
    """Euclidean distance between two convex shapes (0 if they touch or overlap)."""
    v = sub(A.verts[0] if A.sphere is None else A.sphere[0], B.verts[0] if B.sphere is None else B.sphere[0])
    W = []
    for _ in range(it):
        if dot(v, v) < 1e-20: return 0.0
        w = sub(A.support(scl(-1, v)), B.support(v))
        if dot(v, v) - dot(v, w) <= tol * max(dot(v, v), 1e-12) or any(dot(sub(w, x), sub(w, x)) < 1e-24 for x in W):
            return norm(v)
        W.append(w)
        v, W = _closest_on_simplex(W)
        if len(W) == 4: return 0.0
    return norm(v)

def sat_depth(A, B):
    """Separating-axis test over face normals and edge-edge cross products. Returns the largest
    gap (>0: separated, a lower bound of the distance) or, if every axis overlaps, minus the
    smallest overlap (the penetration depth of the polytopes), and the axis."""
    axes = list(A.normals) + list(B.normals)
    for ea in A.edges:
        for eb in B.edges:
            c = cross(ea, eb); L = norm(c)
            if L > 1e-9: axes.append(scl(1/L, c))
    best_gap, best_axis, min_ov, min_axis = -1e300, None, 1e300, None
    for ax in axes:
        pa = [dot(ax, v) for v in A.verts]; pb = [dot(ax, v) for v in B.verts]
        gap = max(min(pb) - max(pa), min(pa) - max(pb))
        if gap > best_gap: best_gap, best_axis = gap, ax
        if -gap < min_ov: min_ov, min_axis = -gap, ax
    if best_gap > 0: return best_gap, best_axis
    return -min_ov, min_axis

def distance(A, B):
    """Signed distance: GJK when apart, minus the SAT penetration depth when overlapping."""
    d = gjk_distance(A, B)
    if d > 1e-7: return d
    s, _ = sat_depth(A, B)
    return min(s, 0.0) if s <= 0 else 0.0
