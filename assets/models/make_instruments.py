#!/usr/bin/env python3
"""Makes lapar's glTF 2.0 models of laparoscopic instruments (Python 3 standard library only).

    assets/models/make_instruments.py --output DIR [--only NAME ...]

writes into DIR (binary glTF, one file each; nothing is downloaded or committed):

  grasper.glb         Maryland dissector: curved, serrated jaws; animation "jaws" opens and closes them
  scissors.glb        curved Metzenbaum scissors: two shearing blades; animation "jaws"
  needle_holder.glb   straight needle holder, one moving jaw with a fine hatch; animation "jaws"
  needle.glb          a 3/8-circle curved needle (radius 10 mm, 23.6 mm of wire) with its thread,
                      lying on the plate
  loaded_needle.glb   the needle as the needle holder's jaws should hold it, in an instrument's
                      frame (for a model carried by a tracked tip)
  needle_driving.glb  the demonstration: a needle holder drives the needle along its curvature
                      through a tissue pad (entry, under, out), the thread following it (a skin);
                      animation "drive"

Conventions (those of lapar's model_3d overlays, docs/LESSONS.md): metres, glTF +y up (away from
the plate, towards the camera), +x to the right. An instrument's origin is the tip of its closed
jaws, its shaft runs along +z (5 mm across, ~300 mm long) to the handle, its jaws turn about the
+y axis at the hinge (node "<name>_jaw_a"/"_jaw_b"), so seen from above they open in the plate's
plane. The demonstration's origin is the middle of the pad's underside: it stands on the plate.
Materials are metallic-roughness PBR (steel, black insulation, plastic, suture, tissue); meshes
are indexed with smooth normals and hard edges where the shape has them.

The output is deterministic (the same bytes on every run), so golden images can be taken of it.
"""

import argparse
import json
import math
import struct
import sys
from pathlib import Path

MM = 0.001  # geometry is written in millimetres, stored in metres

# ---------------------------------------------------------------------------------------------
# Small vector and quaternion helpers (tuples)


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    return (a[0] / n, a[1] / n, a[2] / n) if n > 1e-12 else (0.0, 0.0, 0.0)


def quat_axis_angle(axis, angle_rad):
    axis = normalize(axis)
    s = math.sin(angle_rad / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle_rad / 2))


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_rotate(q, v):
    p = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return (p[0], p[1], p[2])


def quat_from_axes(x, y, z):
    """The rotation taking the unit axes to the orthonormal columns x, y, z."""
    m00, m01, m02 = x[0], y[0], z[0]
    m10, m11, m12 = x[1], y[1], z[1]
    m20, m21, m22 = x[2], y[2], z[2]
    trace = m00 + m11 + m22
    if trace > 0:
        s = 0.5 / math.sqrt(trace + 1.0)
        q = ((m21 - m12) * s, (m02 - m20) * s, (m10 - m01) * s, 0.25 / s)
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        q = (0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s)
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        q = ((m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        q = ((m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s)
    n = math.sqrt(sum(c * c for c in q))
    q = tuple(c / n for c in q)
    return q if q[3] >= 0 else tuple(-c for c in q)


def smoothstep(t):
    t = min(max(t, 0.0), 1.0)
    return t * t * (3 - 2 * t)


# ---------------------------------------------------------------------------------------------
# Meshes: indexed triangles in millimetres, normals from the faces (smooth within a part; hard
# edges where a profile repeats a point)


class Part:
    """One closed (or open) surface: positions, triangles; normals are made by finish()."""

    def __init__(self):
        self.positions = []
        self.triangles = []

    def grid(self, rings, closed=True):
        """Quads between consecutive rings (lists of points of equal length); returns the index
        of each ring's first vertex."""
        n = len(rings[0])
        starts = []
        for ring in rings:
            assert len(ring) == n
            starts.append(len(self.positions))
            self.positions.extend(ring)
        segments = n if closed else n - 1
        for r in range(len(rings) - 1):
            for j in range(segments):
                a = starts[r] + j
                b = starts[r] + (j + 1) % n
                c = starts[r + 1] + (j + 1) % n
                d = starts[r + 1] + j
                self.triangles.append((a, b, c))
                self.triangles.append((a, c, d))
        return starts

    def cap(self, ring, reverse=False):
        """A fan over a (convex enough) ring, with its own vertices (a hard edge)."""
        centre = mul(ring[0], 0.0)
        for p in ring:
            centre = add(centre, mul(p, 1.0 / len(ring)))
        base = len(self.positions)
        self.positions.append(centre)
        self.positions.extend(ring)
        n = len(ring)
        for j in range(n):
            a, b = base + 1 + j, base + 1 + (j + 1) % n
            self.triangles.append((base, b, a) if reverse else (base, a, b))

    def transform(self, f):
        self.positions = [f(p) for p in self.positions]
        return self

    def signed_volume(self):
        v = 0.0
        for a, b, c in self.triangles:
            v += dot(self.positions[a], cross(self.positions[b], self.positions[c]))
        return v / 6.0

    def make_outward(self):
        """Closed parts: flips every triangle when the surface's volume comes out negative."""
        if self.signed_volume() < 0:
            self.triangles = [(a, c, b) for a, b, c in self.triangles]
        return self

    def normals(self):
        acc = [(0.0, 0.0, 0.0)] * len(self.positions)
        for a, b, c in self.triangles:
            pa, pb, pc = self.positions[a], self.positions[b], self.positions[c]
            n = cross(sub(pb, pa), sub(pc, pa))  # area-weighted
            acc[a] = add(acc[a], n)
            acc[b] = add(acc[b], n)
            acc[c] = add(acc[c], n)
        out = []
        for n in acc:
            n = normalize(n)
            out.append(n if n != (0.0, 0.0, 0.0) else (0.0, 1.0, 0.0))
        return out


def merge(parts):
    out = Part()
    for p in parts:
        base = len(out.positions)
        out.positions.extend(p.positions)
        out.triangles.extend((a + base, b + base, c + base) for a, b, c in p.triangles)
    return out


def profile_with_corners(points, sharp):
    """A closed 2D profile with every point whose index is in `sharp` repeated (a hard edge)."""
    out = []
    for i, p in enumerate(points):
        out.append(p)
        if i in sharp:
            out.append(p)
    return out


def lathe(profile, segments=32, sharp=()):
    """A surface of revolution about +z: profile is [(z, r), ...] from one pole (r = 0) to the
    other; points whose index is in `sharp` become hard edges."""
    prof = []
    for i, p in enumerate(profile):
        prof.append(p)
        if i in sharp:
            prof.append(p)
    rings = []
    for z, r in prof:
        rings.append([(r * math.cos(2 * math.pi * k / segments),
                       r * math.sin(2 * math.pi * k / segments), z) for k in range(segments)])
    part = Part()
    part.grid(rings)
    return part.make_outward()


def loft(sections, capped=True):
    """Rings of 3D points along a path, capped at both ends: a closed solid."""
    part = Part()
    part.grid(sections)
    if capped:
        part.cap(sections[0])
        part.cap(sections[-1], reverse=True)
    return part.make_outward()


def box(centre, size, corner=0.0):
    """An axis-aligned box (mm), optionally with its x-parallel edges rounded by `corner`."""
    cx, cy, cz = centre
    hx, hy, hz = size[0] / 2, size[1] / 2, size[2] / 2
    if corner <= 0:
        ring2d = [(hz, hy), (-hz, hy), (-hz, -hy), (hz, -hy)]
        ring2d = profile_with_corners(ring2d, {0, 1, 2, 3})
    else:
        ring2d = []
        for k, (sz, sy) in enumerate([(1, 1), (-1, 1), (-1, -1), (1, -1)]):
            start = math.pi / 2 * k
            for j in range(5):
                a = start + math.pi / 2 * j / 4
                ring2d.append(((hz - corner) * sz + corner * math.cos(a),
                               (hy - corner) * sy + corner * math.sin(a)))
    rings = [[(cx + x, cy + y, cz + z) for z, y in ring2d] for x in (-hx, hx)]
    return loft(rings)


def sweep(path, radius, segments=10, caps=True):
    """A tube of `radius(i)` (mm) along a polyline path, rings kept square to it by parallel
    transport (no twist)."""
    tangents = []
    for i in range(len(path)):
        a = path[max(i - 1, 0)]
        b = path[min(i + 1, len(path) - 1)]
        tangents.append(normalize(sub(b, a)))
    t0 = tangents[0]
    helper = (0.0, 1.0, 0.0) if abs(t0[1]) < 0.9 else (1.0, 0.0, 0.0)
    n = normalize(cross(t0, helper))
    rings = []
    for i, p in enumerate(path):
        t = tangents[i]
        n = normalize(sub(n, mul(t, dot(n, t))))
        b = cross(t, n)
        r = radius(i)
        rings.append([add(p, add(mul(n, r * math.cos(2 * math.pi * k / segments)),
                                 mul(b, r * math.sin(2 * math.pi * k / segments))))
                      for k in range(segments)])
    return loft(rings, capped=caps)


# ---------------------------------------------------------------------------------------------
# glTF 2.0 binary writer

FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


class Gltf:
    def __init__(self, name):
        self.json = {
            "asset": {"version": "2.0", "generator": "lapar assets/models/make_instruments.py",
                      "copyright": "generated by lapar (no third-party content)"},
            "scene": 0, "scenes": [{"name": name, "nodes": []}], "nodes": [], "meshes": [],
            "materials": [], "accessors": [], "bufferViews": [], "buffers": [],
        }
        self.bin = bytearray()
        self.material_index = {}

    def _view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        view = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            view["target"] = target
        self.bin.extend(data)
        self.json["bufferViews"].append(view)
        return len(self.json["bufferViews"]) - 1

    def accessor(self, rows, kind, component=FLOAT, target=None, bounds=False):
        """rows: a list of tuples (or scalars); kind: SCALAR, VEC2, VEC3, VEC4, MAT4."""
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[kind]
        flat = []
        for r in rows:
            if width == 1:
                flat.append(r)
            else:
                assert len(r) == width
                flat.extend(r)
        fmt = {FLOAT: "f", UBYTE: "B", USHORT: "H", UINT: "I"}[component]
        data = struct.pack("<%d%s" % (len(flat), fmt), *flat)
        acc = {"bufferView": self._view(data, target), "componentType": component,
               "count": len(rows), "type": kind}
        if bounds:
            # min/max of the values as stored (float32), as the spec asks for positions.
            stored = struct.unpack("<%d%s" % (len(flat), fmt), data)
            acc["min"] = [min(stored[i::width]) for i in range(width)]
            acc["max"] = [max(stored[i::width]) for i in range(width)]
        self.json["accessors"].append(acc)
        return len(self.json["accessors"]) - 1

    def material(self, spec):
        name = spec["name"]
        if name not in self.material_index:
            m = {"name": name, "pbrMetallicRoughness": {
                "baseColorFactor": list(spec["color"]) + [1.0],
                "metallicFactor": spec["metallic"], "roughnessFactor": spec["roughness"]}}
            self.json["materials"].append(m)
            self.material_index[name] = len(self.json["materials"]) - 1
        return self.material_index[name]

    def mesh(self, name, parts, skin_attributes=None):
        """parts: [(Part, material spec)]; skin_attributes: (joints, weights) per vertex of a
        single part."""
        primitives = []
        for part, spec in parts:
            positions = [mul(p, MM) for p in part.positions]
            attributes = {
                "POSITION": self.accessor(positions, "VEC3", target=ARRAY_BUFFER, bounds=True),
                "NORMAL": self.accessor(part.normals(), "VEC3", target=ARRAY_BUFFER),
            }
            if skin_attributes:
                joints, weights = skin_attributes
                attributes["JOINTS_0"] = self.accessor(joints, "VEC4", UBYTE, ARRAY_BUFFER)
                attributes["WEIGHTS_0"] = self.accessor(weights, "VEC4", FLOAT, ARRAY_BUFFER)
            flat = [i for t in part.triangles for i in t]
            component = USHORT if len(part.positions) < 65536 else UINT
            primitives.append({
                "attributes": attributes,
                "indices": self.accessor(flat, "SCALAR", component, ELEMENT_ARRAY_BUFFER),
                "material": self.material(spec), "mode": 4})
        self.json["meshes"].append({"name": name, "primitives": primitives})
        return len(self.json["meshes"]) - 1

    def node(self, name, mesh=None, translation=None, rotation=None, children=None, root=False,
             skin=None):
        n = {"name": name}
        if mesh is not None:
            n["mesh"] = mesh
        if skin is not None:
            n["skin"] = skin
        if translation is not None and any(abs(c) > 0 for c in translation):
            n["translation"] = [c * MM for c in translation]
        if rotation is not None and abs(rotation[3] - 1.0) > 1e-12:
            n["rotation"] = list(rotation)
        if children:
            n["children"] = list(children)
        self.json["nodes"].append(n)
        index = len(self.json["nodes"]) - 1
        if root:
            self.json["scenes"][0]["nodes"].append(index)
        return index

    def add_child(self, parent, child):
        self.json["nodes"][parent].setdefault("children", []).append(child)

    def animation(self, name, times, channels):
        """channels: [(node, path, values)] sampled at `times` (LINEAR); translations in mm."""
        anim = {"name": name, "samplers": [], "channels": []}
        t = self.accessor(times, "SCALAR", bounds=True)
        for node, path, values in channels:
            if path == "translation":
                values = [mul(v, MM) for v in values]
            kind = "VEC4" if path == "rotation" else "VEC3"
            anim["samplers"].append({"input": t, "output": self.accessor(values, kind),
                                     "interpolation": "LINEAR"})
            anim["channels"].append({"sampler": len(anim["samplers"]) - 1,
                                     "target": {"node": node, "path": path}})
        self.json.setdefault("animations", []).append(anim)

    def glb(self):
        while len(self.bin) % 4:
            self.bin.append(0)
        self.json["buffers"] = [{"byteLength": len(self.bin)}]
        text = json.dumps(self.json, separators=(",", ":"), sort_keys=True).encode("utf-8")
        text += b" " * ((4 - len(text) % 4) % 4)
        total = 12 + 8 + len(text) + 8 + len(self.bin)
        out = struct.pack("<III", 0x46546C67, 2, total)
        out += struct.pack("<II", len(text), 0x4E4F534A) + text
        out += struct.pack("<II", len(self.bin), 0x004E4942) + bytes(self.bin)
        return out


# ---------------------------------------------------------------------------------------------
# Materials (linear base colours)

STEEL = {"name": "steel", "color": (0.80, 0.80, 0.82), "metallic": 1.0, "roughness": 0.32}
DARK_STEEL = {"name": "dark_steel", "color": (0.55, 0.56, 0.58), "metallic": 1.0, "roughness": 0.4}
INSULATION = {"name": "insulation", "color": (0.022, 0.022, 0.025), "metallic": 0.0,
              "roughness": 0.42}
PLASTIC = {"name": "handle_plastic", "color": (0.10, 0.10, 0.11), "metallic": 0.0,
           "roughness": 0.6}
KNOB = {"name": "rotation_knob", "color": (0.06, 0.18, 0.55), "metallic": 0.0, "roughness": 0.5}
NEEDLE = {"name": "needle_steel", "color": (0.70, 0.70, 0.73), "metallic": 1.0, "roughness": 0.25}
SUTURE = {"name": "suture_violet", "color": (0.26, 0.05, 0.55), "metallic": 0.0,
          "roughness": 0.65}
TISSUE = {"name": "tissue_pad", "color": (0.42, 0.13, 0.11), "metallic": 0.0, "roughness": 0.55}
INCISION = {"name": "incision", "color": (0.30, 0.03, 0.03), "metallic": 0.0, "roughness": 0.7}

# ---------------------------------------------------------------------------------------------
# Instruments (mm; origin at the closed jaws' tip, shaft along +z, hinge axis +y)

SHAFT_RADIUS = 2.5
SHAFT_LENGTH = 300.0
COLLAR_LENGTH = 12.0


def shaft_parts(hinge_z):
    """Collar (steel clevis at the hinge), insulated shaft, rotation knob and pistol handle."""
    r = SHAFT_RADIUS
    z0 = hinge_z - 1.8  # the clevis reaches a little past the hinge
    collar = lathe([(z0, 0.0), (z0, 1.5), (z0 + 0.35, 2.15), (z0 + 1.0, r), (hinge_z + COLLAR_LENGTH, r),
                    (hinge_z + COLLAR_LENGTH, 0.0)], segments=36, sharp={1, 4})
    # The hinge pin: its axis is +y (a lathe about z turned onto y).
    pin = lathe([(-r - 0.12, 0.0), (-r - 0.12, 0.75), (r + 0.12, 0.75), (r + 0.12, 0.0)],
                segments=16, sharp={1, 2})
    pin.transform(lambda p: (p[0], p[2], hinge_z + p[1])).make_outward()
    s0 = hinge_z + COLLAR_LENGTH - 0.5
    s1 = hinge_z + SHAFT_LENGTH
    ri = r + 0.12
    insulation = lathe([(s0, 0.0), (s0, r - 0.1), (s0 + 0.6, ri), (s1, ri), (s1, 0.0)], segments=36,
                       sharp={1, 3})
    k0 = s1
    knob = lathe([(k0, 0.0), (k0, 3.0), (k0 + 3, 7.0), (k0 + 14, 7.0), (k0 + 17, 5.5),
                  (k0 + 17, 0.0)], segments=24, sharp={1, 2, 3, 4})
    barrel = lathe([(k0 + 17, 0.0), (k0 + 17, 9.0), (k0 + 60, 9.0), (k0 + 64, 0.0)], segments=24,
                   sharp={1, 2})
    grip = box((0.0, -45.0, 0.0), (14.0, 80.0, 22.0), corner=5.0)
    angle = math.radians(-18)
    grip.transform(lambda p: (p[0], p[1] * math.cos(angle) - p[2] * math.sin(angle),
                              k0 + 45 + p[1] * math.sin(angle) + p[2] * math.cos(angle)))
    return [(collar, STEEL), (pin, DARK_STEEL), (insulation, INSULATION), (knob, KNOB),
            (merge([barrel, grip]), PLASTIC)]


def jaw_part(length, half_width, half_height, side, bend=0.0, teeth=(0.0, 1.0), tip_round=0.25,
             sections=None, blade=False):
    """One jaw in its hinge's frame (hinge at the origin, tip at z = -length): a loft of
    D-shaped sections (grasping faces at x = 0 facing each other, `side` -1: the jaw on -x), or
    a scissor blade (`blade`: a thin wedge, stacked in y by side, its edge facing the other).
    bend: how far the tip curves towards +x (Maryland, Metzenbaum). teeth: (depth, pitch)."""
    depth, pitch = teeth
    n = sections or max(int(math.ceil(length / (pitch / 2))), 24)
    rings = []
    for i in range(n + 1):
        s = i / n
        z = -length * s
        cx = bend * s * s
        # Tangent in the x-z plane, and the section's in-plane axis.
        tx, tz = 2 * bend * s, -length
        tl = math.hypot(tx, tz)
        ux, uz = -tz / tl, tx / tl  # perpendicular to the tangent, pointing to +x
        if ux < 0:
            ux, uz = -ux, -uz
        w = half_width(s)
        h = half_height(s)
        if s > 1 - tip_round:
            k = (s - (1 - tip_round)) / tip_round
            f = math.sqrt(max(1 - k * k, 0.0))
            w, h = max(w * f, 0.05), max(h * f, 0.05)
        if blade:
            t = h * 2
            edge = 0.14 * t
            if side < 0:  # on top (y 0..t), edge on +x
                prof = [(-w, 0.0), (w, 0.0), (w, edge), (0.15 * w, t), (-0.85 * w, t), (-w, 0.7 * t)]
            else:  # below (y -t..0), edge on -x
                prof = [(w, 0.0), (-w, 0.0), (-w, -edge), (-0.15 * w, -t), (0.85 * w, -t), (w, -0.7 * t)]
            prof = profile_with_corners(prof, {0, 1, 2, 3, 4, 5})
        else:
            face = 0.0
            if depth > 0:
                face = depth * ((i % 2) - 0.5)  # interlocking transverse ridges
            back = []
            steps = 12
            for k in range(steps + 1):
                a = math.pi / 2 + math.pi * k / steps  # from +y round the back (-x) to -y
                back.append((face + w * math.cos(a) * 1.0, h * math.sin(a)))
            if side > 0:
                back = [(-x + 2 * face, y) for x, y in back]
            prof = profile_with_corners(back, {0, steps})
        ring = [(cx + ux * px, py, z + uz * px) for px, py in prof]
        rings.append(ring)
    return loft(rings)


def instrument(name, jaw_length, jaws, jaw_animation):
    """jaws: [(node suffix, Part, material)]; jaw_animation: per jaw its open angle (degrees)."""
    g = Gltf(name)
    hinge = jaw_length
    shaft_mesh = g.mesh(name + "_shaft", shaft_parts(hinge))
    children = [g.node(name + "_shaft", mesh=shaft_mesh)]
    jaw_nodes = []
    for suffix, part, spec in jaws:
        mesh = g.mesh(name + "_" + suffix, [(part, spec)])
        jaw_nodes.append(g.node(name + "_" + suffix, mesh=mesh, translation=(0.0, 0.0, hinge)))
    children.extend(jaw_nodes)
    g.node(name, children=children, root=True)
    # Opens over 0.7 s, holds, closes over 0.7 s, holds closed: a 2 s loop.
    times = [round(0.05 * k, 4) for k in range(41)]

    def opening(t):
        if t < 0.7:
            return smoothstep(t / 0.7)
        if t < 1.0:
            return 1.0
        if t < 1.7:
            return 1.0 - smoothstep((t - 1.0) / 0.7)
        return 0.0

    channels = []
    for node, angle in zip(jaw_nodes, jaw_animation):
        if angle == 0:
            continue
        values = [quat_axis_angle((0, 1, 0), math.radians(angle) * opening(t)) for t in times]
        channels.append((node, "rotation", values))
    g.animation("jaws", times, channels)
    return g


def grasper():
    length = 19.0
    teeth = (0.16, 0.8)

    def w(s):
        return 1.45 - 0.75 * s

    def h(s):
        return 1.25 - 0.6 * s

    jaw_a = jaw_part(length, w, h, -1, bend=3.2, teeth=teeth, tip_round=0.12)
    jaw_b = jaw_part(length, w, h, +1, bend=3.2, teeth=teeth, tip_round=0.12)
    return instrument("grasper", length, [("jaw_a", jaw_a, STEEL), ("jaw_b", jaw_b, STEEL)],
                      [28.0, -28.0])


def scissors():
    length = 16.0

    def w(s):
        return 1.7 - 0.75 * s

    def h(s):
        return 0.42 - 0.12 * s

    blade_a = jaw_part(length, w, h, -1, bend=3.0, sections=40, tip_round=0.1, blade=True)
    blade_b = jaw_part(length, w, h, +1, bend=3.0, sections=40, tip_round=0.1, blade=True)
    return instrument("scissors", length, [("jaw_a", blade_a, STEEL), ("jaw_b", blade_b, STEEL)],
                      [22.0, -22.0])


def needle_holder_jaws():
    length = 9.5

    def w(s):
        return 1.6 - 0.35 * s

    def h(s):
        return 1.35 - 0.4 * s

    teeth = (0.08, 0.4)
    jaw_a = jaw_part(length, w, h, -1, teeth=teeth, tip_round=0.22)
    jaw_b = jaw_part(length, w, h, +1, teeth=teeth, tip_round=0.22)
    return length, jaw_a, jaw_b


def needle_holder():
    jaw_length, jaw_a, jaw_b = needle_holder_jaws()
    # Single action: jaw b is fixed to the shaft, jaw a opens.
    return instrument("needle_holder", jaw_length, [("jaw_a", jaw_a, STEEL), ("jaw_b", jaw_b, STEEL)],
                      [30.0, 0.0])


# ---------------------------------------------------------------------------------------------
# Needle and thread

NEEDLE_RADIUS = 10.0            # mm: the needle's circle (3/8 of it: 23.6 mm of wire)
NEEDLE_ARC_DEG = 135.0          # 3/8 circle
NEEDLE_WIRE = 0.36              # mm, the wire's radius
THREAD_RADIUS = 0.32            # mm (drawn a little thicker than 3-0 so it reads on video)


def needle_part(centre_angle_points):
    """The needle along points of its arc from the tip to the swaged end: a cutting point (taper
    over the first 3 mm) and the swage a little thicker over the last 2 mm."""
    path = centre_angle_points
    total = sum(length(sub(path[i + 1], path[i])) for i in range(len(path) - 1))
    along = [0.0]
    for i in range(len(path) - 1):
        along.append(along[-1] + length(sub(path[i + 1], path[i])))

    def radius(i):
        d = along[i]
        if d < 3.0:
            return max(NEEDLE_WIRE * math.sqrt(d / 3.0), 0.015)
        if d > total - 2.0:
            return NEEDLE_WIRE * 1.18
        return NEEDLE_WIRE

    return sweep(path, radius, segments=12)


def arc_points(centre, e1, e2, radius, a0_deg, a1_deg, count):
    out = []
    for k in range(count + 1):
        a = math.radians(a0_deg + (a1_deg - a0_deg) * k / count)
        out.append(add(centre, add(mul(e1, radius * math.cos(a)), mul(e2, radius * math.sin(a)))))
    return out


def bezier(p0, p1, p2, p3, t):
    u = 1 - t
    return add(add(mul(p0, u * u * u), mul(p1, 3 * u * u * t)),
               add(mul(p2, 3 * u * t * t), mul(p3, t * t * t)))


def resample(points, count):
    """`count` + 1 points evenly spaced along a polyline."""
    along = [0.0]
    for i in range(len(points) - 1):
        along.append(along[-1] + length(sub(points[i + 1], points[i])))
    out = []
    j = 0
    for k in range(count + 1):
        d = along[-1] * k / count
        while j < len(points) - 2 and along[j + 1] < d:
            j += 1
        span = along[j + 1] - along[j]
        f = (d - along[j]) / span if span > 0 else 0.0
        out.append(add(points[j], mul(sub(points[j + 1], points[j]), f)))
    return out


def thread_path(start, start_dir, waypoints, count):
    """From the needle's swage (leaving along start_dir, then sagging) in a smooth curve down to
    the first waypoint, touching down along the next leg, then straight through the others;
    `count` + 1 evenly spaced points."""
    first = waypoints[0]
    reach = length(sub(first, start))
    c1 = add(add(start, mul(start_dir, min(1.5, 0.1 * reach))), (0.0, -0.25 * reach, 0.0))
    after = normalize(sub(waypoints[1], first)) if len(waypoints) > 1 else start_dir
    c2 = sub(first, mul(after, 0.4 * reach))
    dense = [bezier(start, c1, c2, first, k / 40.0) for k in range(41)]
    for w in waypoints[1:]:
        dense.append(w)
    return resample(dense, count)


def smoothed(points, passes):
    """Laplacian smoothing of a polyline's inner points (its ends stay)."""
    for _ in range(passes):
        points = [points[0]] + [mul(add(add(points[i - 1], points[i + 1]), mul(points[i], 2.0)), 0.25)
                                for i in range(1, len(points) - 1)] + [points[-1]]
    return points


def needle():
    """The needle lying on the plate (its plane the plate's), the thread trailing from it."""
    g = Gltf("needle")
    y = NEEDLE_WIRE * 1.2
    centre = (0.0, y, 0.0)
    e1, e2 = (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)
    # Tip at 22.5 degrees, swage at 157.5: the arc's chord along x, its bow towards -z.
    pts = arc_points(centre, e1, e2, NEEDLE_RADIUS, 22.5, 22.5 + NEEDLE_ARC_DEG, 72)
    needle_mesh = needle_part(pts)
    swage = pts[-1]
    leave = normalize(sub(pts[-1], pts[-2]))
    ty = THREAD_RADIUS
    thread = smoothed(thread_path(swage, leave, [(-22.0, ty, 6.0), (-34.0, ty, 14.0), (-40.0, ty, 28.0)],
                                  60), 12)
    thread_mesh = sweep(thread, lambda i: THREAD_RADIUS, segments=10)
    mesh = g.mesh("needle", [(needle_mesh, NEEDLE), (thread_mesh, SUTURE)])
    g.node("needle", mesh=mesh, root=True)
    return g


def loaded_needle():
    """The needle as a needle holder should hold it, in an instrument's frame (origin at the
    jaws' tip, shaft along +z, hinge axis +y): across the jaws 2.5 mm from their end, two thirds
    from its point, its plane square to the shaft, the point turned away from +y; the thread
    hanging from the swage. For a model_3d overlay carried by a tracked tip."""
    g = Gltf("loaded_needle")
    r = NEEDLE_RADIUS
    grip = (0.0, 0.0, 2.5)
    centre = add(grip, (r, 0.0, 0.0))
    e1, e2 = (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    tip_angle = -NEEDLE_ARC_DEG * 2.0 / 3.0
    pts = arc_points(centre, e1, e2, r, tip_angle, tip_angle + NEEDLE_ARC_DEG, 72)
    swage = pts[-1]
    leave = normalize(sub(pts[-1], pts[-2]))
    hang = [add(swage, (5.0, -6.0, 10.0)), add(swage, (7.0, -14.0, 22.0)),
            add(swage, (8.0, -22.0, 34.0))]
    thread = smoothed(thread_path(swage, leave, hang, 50), 10)
    mesh = g.mesh("loaded_needle", [(needle_part(pts), NEEDLE),
                                    (sweep(thread, lambda i: THREAD_RADIUS, segments=10), SUTURE)])
    g.node("loaded_needle", mesh=mesh, root=True)
    return g


# ---------------------------------------------------------------------------------------------
# The needle-driving demonstration

PAD = (36.0, 5.0, 24.0)     # mm: tissue pad (x along the wound, y thickness, z across it)
TILT_DEG = 45.0             # the needle holder's shaft rises this much from the pad
ENTRY_SIN = 0.85            # the circle meets the pad's top where sin(angle) is this
THREAD_JOINTS = 40
DRIVE_FPS = 20.0


def driving():
    g = Gltf("needle_driving")
    r = NEEDLE_RADIUS
    top = PAD[1]
    tilt = math.radians(TILT_DEG)
    axis = (math.cos(tilt), math.sin(tilt), 0.0)  # the needle circle's axis = the holder's shaft
    # Driver frame (local x = axis, local z = world z): a circle point at angle phi is at local
    # (0, -r sin(phi), r cos(phi)); world height above the centre -r sin(phi) cos(tilt).
    q_tilt = quat_axis_angle((0, 0, 1), tilt)
    centre_height = top + ENTRY_SIN * r * math.cos(tilt)
    x_offset = -r * ENTRY_SIN * math.sin(tilt)  # so the bite lies over the pad's middle
    centre = (x_offset, centre_height, 0.0)
    entry = 180.0 - math.degrees(math.asin(ENTRY_SIN))   # tip angle where it enters the pad
    exit_ = math.degrees(math.asin(ENTRY_SIN))           # and where it comes out
    tip0 = entry + 10.0

    def local(phi_deg):
        a = math.radians(phi_deg)
        return (0.0, -r * math.sin(a), r * math.cos(a))

    # The pad, with the wound across the bite's middle (along x), on the plate.
    pad = box((0.0, top / 2, 0.0), PAD, corner=1.6)  # (c below)
    incision = box((0.0, top + 0.01, 0.0), (PAD[0] - 12.0, 0.1, 0.7))
    pad_mesh = g.mesh("tissue_pad", [(pad, TISSUE), (incision, INCISION)])
    pad_node = g.node("tissue_pad", mesh=pad_mesh)

    # The needle in the driver's frame at the start (tip above the entry point).
    pts = [local(tip0 + NEEDLE_ARC_DEG * k / 72) for k in range(73)]
    needle_mesh = g.mesh("needle", [(needle_part(pts), NEEDLE)])
    needle_node = g.node("needle", mesh=needle_mesh)

    # The needle holder grips the needle two thirds from its tip, the wire across its jaws
    # 2.5 mm from their end, the shaft along the circle's axis.
    grip_phi = tip0 + NEEDLE_ARC_DEG * 2.0 / 3.0
    grip = local(grip_phi)
    a = math.radians(grip_phi)
    inst_y = (0.0, -math.cos(a), -math.sin(a))     # the wire's direction at the grip
    inst_z = (1.0, 0.0, 0.0)                       # towards the handle
    inst_x = cross(inst_y, inst_z)
    jaw_length, jaw_a, jaw_b = needle_holder_jaws()
    holder_shaft = g.mesh("needle_holder_shaft", shaft_parts(jaw_length))
    jaws_mesh = g.mesh("needle_holder_jaws", [(merge([jaw_a, jaw_b]), STEEL)])
    jaws_node = g.node("needle_holder_jaws", mesh=jaws_mesh, translation=(0.0, 0.0, jaw_length))
    shaft_node = g.node("needle_holder_shaft", mesh=holder_shaft)
    holder = g.node("needle_holder", translation=sub(grip, (2.5 + NEEDLE_WIRE, 0.0, 0.0)),
                    rotation=quat_from_axes(inst_x, inst_y, inst_z), children=[shaft_node, jaws_node])
    driver = g.node("driver", translation=centre, rotation=q_tilt, children=[needle_node, holder])

    # The thread: a tube bound to a chain of joints, each posed on the thread's path per frame.
    rest_step = 2.0
    rings = []
    joints_of, weights_of = [], []
    segments = 10
    for j in range(THREAD_JOINTS + 1):
        x = j * rest_step
        rings.append([(x, THREAD_RADIUS * math.cos(2 * math.pi * k / segments),
                       THREAD_RADIUS * math.sin(2 * math.pi * k / segments)) for k in range(segments)])
    thread = Part()
    thread.grid(rings)
    for j in range(THREAD_JOINTS + 1):
        joints_of.extend([(j, 0, 0, 0)] * segments)
        weights_of.extend([(1.0, 0.0, 0.0, 0.0)] * segments)
    # Caps: their vertices follow the end joints.
    thread.cap(rings[0], reverse=True)
    joints_of.extend([(0, 0, 0, 0)] * (segments + 1))
    weights_of.extend([(1.0, 0.0, 0.0, 0.0)] * (segments + 1))
    thread.cap(rings[-1])
    joints_of.extend([(THREAD_JOINTS, 0, 0, 0)] * (segments + 1))
    weights_of.extend([(1.0, 0.0, 0.0, 0.0)] * (segments + 1))
    thread.make_outward()
    joint_nodes = [g.node("thread_%02d" % j, translation=(j * rest_step, 0.0, 0.0))
                   for j in range(THREAD_JOINTS + 1)]
    inverse_binds = []
    for j in range(THREAD_JOINTS + 1):
        inverse_binds.append((1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -j * rest_step * MM, 0, 0, 1))
    g.json.setdefault("skins", []).append({
        "name": "thread", "joints": joint_nodes,
        "inverseBindMatrices": g.accessor(inverse_binds, "MAT4")})
    thread_mesh = g.mesh("thread", [(thread, SUTURE)], skin_attributes=(joints_of, weights_of))
    thread_node = g.node("thread", mesh=thread_mesh, skin=0)
    g.node("needle_driving", children=[pad_node, driver, thread_node] + joint_nodes, root=True)

    # Timeline: approach (0-0.8 s), touch the entry (0.8-1.2 s), drive along the curve until the
    # tip is out ~5 mm past the exit (1.2-4.4 s), hold; the loop restarts at 6 s.
    approach = (0.0, 7.0, -5.0)
    total = tip0 - (exit_ - 30.0)  # the tip comes out ~5 mm (the jaws just touch the pad)

    def state(t):
        if t < 0.8:
            k = smoothstep(t / 0.8)
            return mul(approach, 1 - k), 0.0
        if t < 1.2:
            return (0.0, 0.0, 0.0), -10.0 * smoothstep((t - 0.8) / 0.4)
        if t < 4.4:
            return (0.0, 0.0, 0.0), -10.0 - (total - 10.0) * smoothstep((t - 1.2) / 3.2)
        return (0.0, 0.0, 0.0), -total

    times = [round(k / DRIVE_FPS, 4) for k in range(int(6.0 * DRIVE_FPS) + 1)]
    driver_t, driver_r = [], []
    joint_t = [[] for _ in joint_nodes]
    joint_r = [[] for _ in joint_nodes]
    # Where the thread lies on the pad and drops off its edge (towards -x, the entry side).
    hx, hz = PAD[0] / 2, PAD[2] / 2
    c = 1.6  # the pad's rounded edge
    lie = [(-0.55 * hx, top + THREAD_RADIUS, -0.6 * hz), (-0.85 * hx, top + THREAD_RADIUS, -0.7 * hz),
           (-hx + c - (c + THREAD_RADIUS) * 0.707, top - c + (c + THREAD_RADIUS) * 0.707, -0.72 * hz),
           (-hx - THREAD_RADIUS, top - c, -0.75 * hz), (-hx - 3.0, THREAD_RADIUS, -0.78 * hz),
           (-hx - 16.0, THREAD_RADIUS, -0.9 * hz)]
    for t in times:
        offset, spin = state(t)
        q = quat_mul(q_tilt, quat_axis_angle((1, 0, 0), math.radians(spin)))
        position = add(centre, offset)
        driver_t.append(position)
        driver_r.append(q)
        # The swage end and the direction the thread leaves it, in the pad's frame.
        swage_phi = tip0 + NEEDLE_ARC_DEG
        swage = add(position, quat_rotate(q, local(swage_phi)))
        before = add(position, quat_rotate(q, local(swage_phi - 1.0)))
        path = thread_path(swage, normalize(sub(swage, before)), lie, THREAD_JOINTS)
        # Joint frames by parallel transport along the path (x along the thread).
        tangent0 = normalize(sub(path[1], path[0]))
        normal = normalize(cross(tangent0, (0.0, 0.0, 1.0)))
        if length(normal) < 0.5:
            normal = normalize(cross(tangent0, (1.0, 0.0, 0.0)))
        for j, p in enumerate(path):
            a = path[max(j - 1, 0)]
            b = path[min(j + 1, len(path) - 1)]
            tangent = normalize(sub(b, a))
            normal = normalize(sub(normal, mul(tangent, dot(normal, tangent))))
            binormal = cross(tangent, normal)
            joint_t[j].append(p)
            joint_r[j].append(quat_from_axes(tangent, normal, binormal))
    # Keep quaternion keys on one hemisphere (slerp takes the short way between neighbours).
    for series in [driver_r] + joint_r:
        for k in range(1, len(series)):
            if sum(a * b for a, b in zip(series[k - 1], series[k])) < 0:
                series[k] = tuple(-c for c in series[k])
    channels = [(driver, "translation", driver_t), (driver, "rotation", driver_r)]
    for j, node in enumerate(joint_nodes):
        channels.append((node, "translation", joint_t[j]))
        channels.append((node, "rotation", joint_r[j]))
    g.animation("drive", times, channels)
    return g


MODELS = {
    "grasper": grasper,
    "scissors": scissors,
    "needle_holder": needle_holder,
    "needle": needle,
    "loaded_needle": loaded_needle,
    "needle_driving": driving,
}


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", required=True, help="folder to write the .glb files into")
    parser.add_argument("--only", nargs="*", choices=sorted(MODELS), help="just these models")
    args = parser.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    for name in args.only or MODELS:
        data = MODELS[name]().glb()
        path = out / (name + ".glb")
        tmp = path.with_suffix(".glb.tmp")
        tmp.write_bytes(data)
        tmp.replace(path)
        print("made %s (%d bytes)" % (path, len(data)), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
