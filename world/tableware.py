"""Tableware and cutlery with real dimensions: compound convex collision shapes, visual meshes and materials.

Each kind is built in its own "bottom frame": origin at the centre of its footprint on the surface it rests on,
z up. The pybullet body's origin is the centre of mass (pybullet reports and resets the inertial frame), so the
parts are shifted by the computed centre of mass when the body is created.

- plate (class dish): 0.24 m across, a flat 4 mm base and a thin (4 mm) rim wall 2.8 cm high sloping out at
  45 degrees, as 15 convex segments: a top-down pinch can straddle the rim (the plate is too wide for a
  0.135 m gripper opening).
- bowl: 0.15 m across, 6.5 cm high, a 4 mm wall in 12 segments.
- glass: a clear tumbler (7.4 cm across, 11.5 cm high), transparent for the sensor.
- cup: a translucent plastic tumbler (8 cm across, 9.5 cm high).
- spoon, fork, knife: 17, 18 and 20 cm long, flat heads resting on the table; spoon and fork handles rise to
  7 and 6 mm at the neck and rest on their ends, the knife handle is a 11 mm thick bar.

Masses are those of plastic (P&G 2018 used coloured plastic tableware): 120 g plate down to 22 g spoon.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cache, cached_property

import numpy as np
import pybullet as p

from world.geometry import (
    Mesh,
    box_mesh,
    circle_polygon,
    ellipse,
    matrix_to_quat,
    prism_mesh,
    rect_polygon,
    revolve_mesh,
    rot_y,
    yaw_quat,
)

# High-contrast plastic colours (linear-ish sRGB albedo in [0, 1]) and a few furniture colours.
COLOURS: dict[str, tuple[float, float, float]] = {
    "red": (0.80, 0.06, 0.07),
    "green": (0.10, 0.60, 0.18),
    "blue": (0.07, 0.22, 0.80),
    "yellow": (0.95, 0.82, 0.05),
    "orange": (0.97, 0.42, 0.04),
    "purple": (0.45, 0.12, 0.62),
    "pink": (0.93, 0.35, 0.62),
    "cyan": (0.05, 0.65, 0.78),
    "lime": (0.55, 0.85, 0.10),
    "brown": (0.45, 0.25, 0.10),
    "white": (0.93, 0.93, 0.92),
    "black": (0.06, 0.06, 0.07),
    "grey": (0.50, 0.50, 0.50),
    "clear": (0.88, 0.93, 0.96),
    "light_wood": (0.80, 0.71, 0.56),
    "dark_wood": (0.42, 0.28, 0.17),
    "steel": (0.72, 0.73, 0.75),
    "floor": (0.55, 0.55, 0.52),
}

KIND_CLASS: dict[str, str] = {
    "plate": "dish",
    "bowl": "bowl",
    "glass": "glass",
    "cup": "glass",
    "spoon": "cutlery",
    "fork": "cutlery",
    "knife": "cutlery",
}


@dataclass(frozen=True)
class Material:
    """How a surface looks to the sensor model.

    `gloss` is the strength of the specular highlight (0 matte .. 1 mirror-like), `shininess` its Blinn-Phong
    exponent (higher = smaller, sharper spot), `transparency` 0 opaque .. 1 clear glass.
    """

    albedo: tuple[float, float, float]
    gloss: float = 0.1
    shininess: float = 10.0
    transparency: float = 0.0

    @property
    def rgba(self) -> list[float]:
        """The colour pybullet draws (for the observer's view): see-through objects get alpha < 1."""
        return [*self.albedo, 1.0 - 0.75 * self.transparency]


@dataclass(frozen=True)
class Part:
    """One convex collision part in the bottom frame: a box, a cylinder (along z) or a convex hull mesh."""

    shape: str
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[tuple[float, ...], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    half_extents: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    height: float = 0.0
    mesh: Mesh | None = None

    def volume_and_centroid(self) -> tuple[float, np.ndarray]:
        """Volume (m^3) and centroid (bottom frame)."""
        pos = np.asarray(self.position)
        if self.shape == "box":
            hx, hy, hz = self.half_extents
            return 8 * hx * hy * hz, pos
        if self.shape == "cylinder":
            return math.pi * self.radius**2 * self.height, pos
        v, f = self.mesh.vertices, self.mesh.faces
        a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
        vol6 = np.einsum("ij,ij->i", a, np.cross(b, c))
        vol = float(vol6.sum() / 6.0)
        cen = ((a + b + c) * vol6[:, None]).sum(0) / (4.0 * vol6.sum())
        return abs(vol), np.asarray(self.rotation) @ cen + pos

    def inertia(self, mass: float) -> np.ndarray:
        """Inertia tensor (3x3) about the part's own centroid, in the bottom frame (hulls as their box)."""
        rot = np.asarray(self.rotation)
        if self.shape == "cylinder":
            r, h = self.radius, self.height
            local = np.diag([mass * (3 * r * r + h * h) / 12] * 2 + [mass * r * r / 2])
        else:
            if self.shape == "box":
                hx, hy, hz = self.half_extents
            else:
                ext = self.mesh.vertices.max(0) - self.mesh.vertices.min(0)
                hx, hy, hz = ext / 2
            local = np.diag(
                [mass * (hy * hy + hz * hz) / 3, mass * (hx * hx + hz * hz) / 3, mass * (hx * hx + hy * hy) / 3]
            )
        return rot @ local @ rot.T


@dataclass(frozen=True)
class TablewareModel:
    """The geometry and physics of one kind of object (colour-independent)."""

    kind: str
    object_class: str
    parts: tuple[Part, ...]
    visual: Mesh
    mass: float
    footprint: np.ndarray = field(repr=False)  # convex polygon (N, 2) in the bottom frame, conservative
    height: float = 0.0
    gloss: float = 0.5
    shininess: float = 50.0
    transparency: float = 0.0
    lateral_friction: float = 0.5
    # Rolling and spinning friction make Bullet's solver ~8x slower per contact; a multi-point contact manifold
    # already resists spin, and the default damping slows a rolling glass.
    spinning_friction: float = 0.0
    rolling_friction: float = 0.0
    restitution: float = 0.05
    footprint_radius: float = 0.0  # > 0: the footprint is this circle (round objects)

    @cached_property
    def extreme_points(self) -> np.ndarray:
        """Points (N x 3, body frame: about the centre of mass) whose bounding box, at any pose, is that of the
        collision geometry: box corners, points round each cylinder's end circles, hull vertices."""
        pts = []
        for part in self.parts:
            rot, pos = np.asarray(part.rotation), np.asarray(part.position)
            if part.shape == "box":
                h = np.asarray(part.half_extents)
                local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
            elif part.shape == "cylinder":
                a = np.linspace(0.0, 2.0 * math.pi, 32, endpoint=False)
                ring = np.column_stack([part.radius * np.cos(a), part.radius * np.sin(a)])
                ends = (-part.height / 2, part.height / 2)
                local = np.vstack([np.column_stack([ring, np.full(len(a), z)]) for z in ends])
            else:
                local = part.mesh.vertices
            pts.append(local @ rot.T + pos)
        return np.vstack(pts) - self.com

    @property
    def com(self) -> np.ndarray:
        """Centre of mass in the bottom frame (uniform density over the parts)."""
        vols = [pt.volume_and_centroid() for pt in self.parts]
        total = sum(v for v, _ in vols)
        return sum(v * c for v, c in vols) / total

    def inertia_diagonal(self) -> tuple[float, float, float]:
        """Principal moments about the centre of mass (the kinds are symmetric, so the axes are the frame's)."""
        vols = [pt.volume_and_centroid() for pt in self.parts]
        total = sum(v for v, _ in vols)
        com = self.com
        inertia = np.zeros((3, 3))
        for part, (vol, cen) in zip(self.parts, vols, strict=True):
            m = self.mass * vol / total
            d = cen - com
            inertia += part.inertia(m) + m * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        return tuple(float(max(x, 1e-7)) for x in np.diag(inertia))

    def material(self, albedo: Sequence[float]) -> Material:
        """This kind's surface in a given colour."""
        return Material(tuple(float(c) for c in albedo), self.gloss, self.shininess, self.transparency)


# ----------------------------------------------------------------------------------------------------------------
# builders


def _wall_segments(
    r_bottom: float, z_bottom: float, r_top: float, z_top: float, thickness: float, n: int
) -> list[Part]:
    """A thin sloped wall (outer surface from (r_bottom, z_bottom) to (r_top, z_top)) as n convex boxes."""
    dr, dz = r_top - r_bottom, z_top - z_bottom
    slant = math.hypot(dr, dz)
    length = 2.0 * r_top * math.tan(math.pi / n) + 0.002
    parts = []
    for k in range(n):
        phi = 2 * math.pi * k / n
        e_r = np.array([math.cos(phi), math.sin(phi), 0.0])
        e_t = np.array([-math.sin(phi), math.cos(phi), 0.0])
        e_z = np.array([0.0, 0.0, 1.0])
        d = (dr * e_r + dz * e_z) / slant
        nrm = (dz * e_r - dr * e_z) / slant  # outward normal of the outer surface
        mid = 0.5 * (r_bottom + r_top) * e_r + 0.5 * (z_bottom + z_top) * e_z - nrm * thickness / 2
        rot = np.column_stack([nrm, e_t, d])
        parts.append(Part("box", tuple(mid), tuple(map(tuple, rot)), (thickness / 2, length / 2, slant / 2)))
    return parts


def _dish_visual(r_base: float, r_top: float, height: float, wall: float, base: float) -> Mesh:
    """A plate or bowl as a closed surface of revolution (outer wall, lip, inner wall, base top)."""
    slope = (r_top - r_base) / height
    inner_bottom = r_base - wall + slope * base
    profile = [(0.0, 0.0), (r_base, 0.0), (r_top, height), (r_top - wall, height), (inner_bottom, base), (0.0, base)]
    return revolve_mesh(profile, 48)


def _build_plate() -> TablewareModel:
    r_base, r_top, height, wall, base = 0.092, 0.120, 0.028, 0.004, 0.004
    parts = [Part("cylinder", (0.0, 0.0, base / 2), radius=r_base, height=base)]
    parts += _wall_segments(r_base, 0.001, r_top, height, wall, 15)  # 1 + 15: pybullet keeps <= 16
    return TablewareModel(
        "plate",
        "dish",
        tuple(parts),
        _dish_visual(r_base, r_top, height, wall, base),
        0.12,
        circle_polygon(r_top),
        height,
        gloss=0.6,
        shininess=60.0,
        footprint_radius=r_top,
    )


def _build_bowl() -> TablewareModel:
    r_base, r_top, height, wall, base = 0.048, 0.075, 0.065, 0.004, 0.005
    parts = [Part("cylinder", (0.0, 0.0, base / 2), radius=r_base, height=base)]
    parts += _wall_segments(r_base, 0.001, r_top, height, wall, 12)
    return TablewareModel(
        "bowl",
        "bowl",
        tuple(parts),
        _dish_visual(r_base, r_top, height, wall, base),
        0.09,
        circle_polygon(r_top),
        height,
        gloss=0.6,
        shininess=60.0,
        footprint_radius=r_top,
    )


def _tumbler(
    kind: str,
    r_bottom: float,
    r_top: float,
    height: float,
    mass: float,
    transparency: float,
    gloss: float,
    shininess: float,
) -> TablewareModel:
    # Collision: a cylinder of the mean radius (a hull of the cone steps ~2x slower in Bullet).
    body = Part("cylinder", (0.0, 0.0, height / 2), radius=(r_bottom + r_top) / 2, height=height)
    visual = revolve_mesh(
        [
            (0.0, 0.0),
            (r_bottom, 0.0),
            (r_top, height),
            (r_top - 0.003, height),
            (r_bottom - 0.003 + (r_top - r_bottom) * 0.008 / height, 0.008),
            (0.0, 0.008),
        ],
        48,
    )
    return TablewareModel(
        kind,
        "glass",
        (body,),
        visual,
        mass,
        circle_polygon(r_top),
        height,
        gloss=gloss,
        shininess=shininess,
        transparency=transparency,
        footprint_radius=r_top,
    )


def _tilted_handle(x_neck: float, z_neck: float, x_end: float, width: float, thickness: float) -> Part:
    """A flat handle whose bottom runs from height z_neck at x_neck down to the table at x_end."""
    length = math.hypot(x_end - x_neck, z_neck)
    tilt = math.atan2(z_neck, x_end - x_neck)  # +x end goes down
    rot = rot_y(tilt)
    bottom_mid = np.array([(x_neck + x_end) / 2, 0.0, z_neck / 2])
    centre = bottom_mid + rot @ np.array([0.0, 0.0, thickness / 2])
    return Part("box", tuple(centre), tuple(map(tuple, rot)), (length / 2, width / 2, thickness / 2))


def _part_mesh(part: Part) -> Mesh:
    """The visual mesh of a collision part (boxes and hulls)."""
    base = box_mesh(part.half_extents) if part.shape == "box" else part.mesh
    return base.transformed(part.position, np.asarray(part.rotation))


def _build_spoon() -> TablewareModel:
    # Collision parts are boxes: Bullet resolves thin convex hulls ~10x slower than boxes.
    bowl = Part("box", (-0.055, 0.0, 0.003), half_extents=(0.027, 0.016, 0.003))
    handle = _tilted_handle(-0.028, 0.007, 0.085, 0.012, 0.004)
    visual = Mesh.merge([prism_mesh(ellipse(0.030, 0.019, 24, cx=-0.055), 0.0, 0.006), _part_mesh(handle)])
    return TablewareModel(
        "spoon",
        "cutlery",
        (bowl, handle),
        visual,
        0.022,
        rect_polygon(-0.085, 0.085, -0.019, 0.019),
        0.012,
        gloss=0.6,
        shininess=50.0,
    )


def _build_fork() -> TablewareModel:
    head = Part("box", (-0.060, 0.0, 0.0015), half_extents=(0.030, 0.013, 0.0015))
    handle = _tilted_handle(-0.033, 0.006, 0.090, 0.012, 0.004)
    palm = prism_mesh(
        [(-0.055, -0.013), (-0.035, -0.013), (-0.028, -0.008), (-0.028, 0.008), (-0.035, 0.013), (-0.055, 0.013)],
        0.0,
        0.003,
    )
    tines = [
        box_mesh((0.0175, 0.002, 0.0015)).transformed((-0.0725, y, 0.0015)) for y in (-0.0105, -0.0035, 0.0035, 0.0105)
    ]
    visual = Mesh.merge([palm, *tines, _part_mesh(handle)])
    return TablewareModel(
        "fork",
        "cutlery",
        (head, handle),
        visual,
        0.022,
        rect_polygon(-0.090, 0.090, -0.013, 0.013),
        0.010,
        gloss=0.6,
        shininess=50.0,
    )


def _build_knife() -> TablewareModel:
    blade_outline = [
        (-0.100, -0.004),
        (-0.094, -0.010),
        (0.002, -0.010),
        (0.002, 0.010),
        (-0.085, 0.010),
        (-0.097, 0.005),
    ]
    blade = Part("box", (-0.049, 0.0, 0.00125), half_extents=(0.050, 0.0095, 0.00125))
    handle = Part("box", (0.050, 0.0, 0.0055), half_extents=(0.050, 0.0085, 0.0055))
    visual = Mesh.merge([prism_mesh(blade_outline, 0.0, 0.0025), _part_mesh(handle)])
    return TablewareModel(
        "knife",
        "cutlery",
        (blade, handle),
        visual,
        0.030,
        rect_polygon(-0.100, 0.100, -0.010, 0.010),
        0.011,
        gloss=0.6,
        shininess=50.0,
    )


_BUILDERS = {
    "plate": _build_plate,
    "bowl": _build_bowl,
    "glass": lambda: _tumbler("glass", 0.031, 0.037, 0.115, 0.12, 0.9, 0.9, 120.0),
    "cup": lambda: _tumbler("cup", 0.030, 0.040, 0.095, 0.06, 0.45, 0.6, 60.0),
    "spoon": _build_spoon,
    "fork": _build_fork,
    "knife": _build_knife,
}

KINDS = tuple(_BUILDERS)


@cache
def model(kind: str) -> TablewareModel:
    """The model of a kind ('plate', 'bowl', 'glass', 'cup', 'spoon', 'fork', 'knife')."""
    if kind not in _BUILDERS:
        raise KeyError(f"unknown kind {kind!r}; known kinds: {', '.join(KINDS)}")
    return _BUILDERS[kind]()


@cache
def _shape_files(kind: str) -> tuple[str, tuple[str, ...]]:
    """OBJ files of a kind's visual mesh and of its hull parts (written once into the mesh cache)."""
    m = model(kind)
    com = m.com
    visual = m.visual.transformed(-com).write_obj(f"{kind}-visual")
    hulls = tuple(pt.mesh.write_obj(f"{kind}-hull{i}") if pt.shape == "hull" else "" for i, pt in enumerate(m.parts))
    return visual, hulls


def spawn(
    client: int, kind: str, albedo: Sequence[float], position: Sequence[float], yaw: float = 0.0, maximal: bool = True
) -> int:
    """Create one object of `kind` with its centre of mass at `position` and yawed by `yaw`; returns its id."""
    m = model(kind)
    com = m.com
    visual_file, hull_files = _shape_files(kind)
    types, radii, halves, lengths, files, frames, orns = [], [], [], [], [], [], []
    for part, hull_file in zip(m.parts, hull_files, strict=True):
        types.append({"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER, "hull": p.GEOM_MESH}[part.shape])
        radii.append(part.radius)
        halves.append(list(part.half_extents))
        lengths.append(part.height)
        files.append(hull_file)
        frames.append(list(np.asarray(part.position) - com))
        orns.append(list(matrix_to_quat(np.asarray(part.rotation))))
    if len(types) > 16:  # pybullet 3.2.7 silently keeps only the first 16 shapes of an array
        raise ValueError(f"{kind}: a compound shape holds at most 16 parts")
    col = p.createCollisionShapeArray(
        types,
        radii=radii,
        halfExtents=halves,
        lengths=lengths,
        fileNames=files,
        meshScales=[[1, 1, 1]] * len(types),
        collisionFramePositions=frames,
        collisionFrameOrientations=orns,
        physicsClientId=client,
    )
    material = m.material(albedo)
    vis = p.createVisualShape(
        p.GEOM_MESH, fileName=visual_file, rgbaColor=material.rgba, specularColor=[m.gloss] * 3, physicsClientId=client
    )
    body = p.createMultiBody(
        m.mass,
        col,
        vis,
        basePosition=list(position),
        baseOrientation=yaw_quat(yaw),
        useMaximalCoordinates=maximal,
        physicsClientId=client,
    )
    # Maximal coordinates (a plain rigid body) step ~15x faster than a one-link multibody. pybullet then takes
    # the inertia from the compound's bounding box; setting localInertiaDiagonal on such a body zeroes its mass
    # (pybullet 3.2.7), so only multibodies get the computed tensor.
    extra = {} if maximal else {"localInertiaDiagonal": m.inertia_diagonal()}
    p.changeDynamics(
        body,
        -1,
        lateralFriction=m.lateral_friction,
        spinningFriction=m.spinning_friction,
        rollingFriction=m.rolling_friction,
        restitution=m.restitution,
        physicsClientId=client,
        **extra,
    )
    return body


def resolve_colour(colour: str | Sequence[float]) -> tuple[float, float, float]:
    """An albedo from a colour name in COLOURS or an [r, g, b] triple in [0, 1]."""
    if isinstance(colour, str):
        if colour not in COLOURS:
            raise KeyError(f"unknown colour {colour!r}; known colours: {', '.join(COLOURS)} or [r, g, b]")
        return COLOURS[colour]
    rgb = tuple(float(c) for c in colour)
    if len(rgb) != 3 or not all(0.0 <= c <= 1.0 for c in rgb):
        raise ValueError("a colour triple must be [r, g, b] with each value in [0, 1]")
    return rgb
