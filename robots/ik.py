"""Inverse kinematics on Pinocchio: damped least squares with Levenberg-Marquardt damping and joint limits.

The solver works on the robot's planning groups (torso + arm, or any `joints` given), with coupled joints
following their leaders inside the Jacobian. Each attempt is a short LM loop on the SE(3) log error
(`pin.log6`, `pin.Jlog6`, `pin.computeJointJacobians` + `pin.getFrameJacobian`) with an active set at
the joint limits: a joint the step would push past a limit stops there and the other joints take up the rest
of the step, so the solver never leaves the limits and does not stall on them.
What makes it fast is the seed, because one Python-level iteration costs tens of microseconds:
- a profile may name closed-form seeds (`ik_seeds`; the HSR arm has them, robots/hsr/analytic.py), which
  solve full 6-D targets of the default planning group in one iteration;
- otherwise a library of random in-limit configurations and the poses they reach is built once per (frame,
  joints), and the nearest entries to the target are tried first, so most targets converge in 3-5 iterations;
- random restarts follow if those fail.

`free_axis` (a unit vector in the target frame) frees the rotation about that axis: the solver then only asks
the frame's axis to coincide with the target's axis. `base="planar"` adds the base x, y, yaw as variables (a
Pinocchio model with a planar root built from PX, PY, RZ joints); the target is then expressed in the frame in
which the base starts at `base_seed`, and the result carries the base pose found in that frame.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from robots.body import Pose2D
from robots.errors import RobotError

if TYPE_CHECKING:
    from robots.model import Robot

LIBRARY_SIZE = 4000
LIBRARY_SEEDS = 3  # nearest library entries tried before random restarts
RANDOM_RESTARTS_FOLLOW = object()  # yielded by `_candidates` between the informed seeds and the random ones
LIBRARY_SEED = 12345  # the library is deterministic
JLOG_BELOW = 1e-6  # squared error under which Jlog6 ~ identity is skipped
LM_FACTOR = 0.02  # Levenberg-Marquardt damping: lambda = damping + LM_FACTOR * |error|^2
ROTATION_WEIGHT = 0.15  # metres per unit of rotation-matrix difference in nearest-pose look-ups


@dataclass
class IKResult:
    """Outcome of `Robot.solve_ik`.

    `joints` holds the solved joints (the planning groups or the `joints` asked for) and the coupled joints
    that follow them. Errors are the final position error (m) and orientation error (rad; with `free_axis`,
    the angle between the frame's axis and the target's). `base` is the base pose found in whole-body mode,
    else None.
    """

    success: bool
    joints: dict[str, float]
    position_error: float
    orientation_error: float
    iterations: int
    base: Pose2D | None = None
    attempts: int = 0
    message: str = ""

    def __bool__(self) -> bool:  # `if robot.solve_ik(...):` reads naturally
        return self.success


@dataclass
class _Library:
    x: np.ndarray  # (N, n) variable values
    p: np.ndarray  # (N, 3) frame positions
    r: np.ndarray  # (N, 3, 3) frame rotations
    features: np.ndarray = None  # (N, 12): position and weighted rotation, for nearest-pose look-ups
    norms: np.ndarray = None  # (N,) squared norms of the features

    def __post_init__(self) -> None:
        features = np.hstack((self.p, ROTATION_WEIGHT * self.r.reshape(len(self.r), 9)))
        self.features = -2.0 * features  # distance = norms + features @ f (+ |f|^2)
        self.norms = (features**2).sum(axis=1)
        self._axes: dict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def axis(self, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For a free `axis`: where each library frame points it (N, 3), and the features and their norms
        (position and weighted axis direction), cached per axis."""
        key = tuple(axis.tolist())
        out = self._axes.get(key)
        if out is None:
            if len(self._axes) > 16:
                self._axes.clear()
            v = self.r @ axis
            f = np.hstack((self.p, 2.0 * ROTATION_WEIGHT * v))
            out = self._axes[key] = (v, -2.0 * f, (f**2).sum(axis=1))
        return out


@dataclass
class _Solver:
    """Everything fixed for one (frame, joints, base mode): index maps, limits, selection matrix."""

    model: pin.Model
    data: pin.Data
    fid: int
    names: list[str]  # variable names (base variables first in planar mode)
    var: np.ndarray  # q indices of the variables
    lo: np.ndarray
    hi: np.ndarray
    S: np.ndarray  # nv x n: dq = S dx (couplings included)
    couplings: list[tuple[int, int, float, float]]
    followers: list[str]
    q_index: dict[str, int]
    planar: bool
    cols: np.ndarray | slice | None = None  # Jacobian columns of the variables when no coupling mixes them
    qslice: slice | None = None  # the variables as a contiguous slice of q, when they are
    library: _Library | None = None
    seeder: object = None  # closed-form seeds from the profile's `ik_seeds`: target 4x4 -> [variables]


def _planar_model(robot: Robot) -> pin.Model:
    root = pin.JointModelComposite(3)
    root.addJoint(pin.JointModelPX())
    root.addJoint(pin.JointModelPY())
    root.addJoint(pin.JointModelRZ())
    return pin.buildModelFromUrdf(str(robot.urdf_path), root)


def _make_solver(robot: Robot, frame: str, joints: tuple[str, ...], planar: bool) -> _Solver:
    if planar:
        model = robot.__dict__.get("_planar_model")
        if model is None:
            model = _planar_model(robot)
            robot.__dict__["_planar_model"] = model
        offset = 3
    else:
        model, offset = robot.model, 0
    q_index = {name: robot.index(name) + offset for name in robot.joint_names}
    for name in joints:
        if name not in q_index:
            raise RobotError(f"{robot.name} has no joint {name!r} to solve for")
        if name in robot.followers:
            raise RobotError(f"{name} follows its leader; solve for the leader instead")
    var_names = (["base_x", "base_y", "base_yaw"] if planar else []) + list(joints)
    var = np.array(([0, 1, 2] if planar else []) + [q_index[n] for n in joints], dtype=int)
    lo = np.array(([-np.inf] * 3 if planar else []) + [robot.limits(n)[0] for n in joints])
    hi = np.array(([np.inf] * 3 if planar else []) + [robot.limits(n)[1] for n in joints])
    S = np.zeros((model.nv, len(var)))
    S[var, np.arange(len(var))] = 1.0
    couplings = []
    followers = []
    for c in robot.profile.coupled_joints:
        f, lead = q_index[c.joint], q_index[c.leader]
        couplings.append((f, lead, c.multiplier, c.offset))
        if lead in var:
            S[f, int(np.where(var == lead)[0][0])] += c.multiplier
            followers.append(c.joint)
    fid = model.getFrameId(frame)
    if fid >= model.nframes:
        raise RobotError(f"{robot.name} has no frame {frame!r}")
    contiguous = len(var) > 0 and bool(np.all(np.diff(var) == 1))
    qslice = slice(int(var[0]), int(var[-1]) + 1) if contiguous else None
    cols = None
    if not followers:  # plain selection (here q and v indices coincide: 1-DOF joints and a PX-PY-RZ root)
        cols = qslice if contiguous else var
    seeder = None
    if robot.profile.ik_seeds and not planar and list(joints) == list(robot.group_joints):
        module_name, _, func_name = robot.profile.ik_seeds.partition(":")
        try:
            factory = getattr(importlib.import_module(module_name), func_name)
        except (ImportError, AttributeError) as exc:
            raise robot.profile.error(("ik_seeds",), f"cannot import {robot.profile.ik_seeds!r}: {exc}") from None
        seeder = factory(robot, frame)
    return _Solver(
        model,
        model.createData(),
        fid,
        var_names,
        var,
        lo,
        hi,
        S,
        couplings,
        followers,
        q_index,
        planar,
        cols,
        qslice,
        seeder=seeder,
    )


def _library(robot: Robot, solver: _Solver) -> _Library:
    """Random in-limit configurations of the (non-base) variables and the frame poses they reach."""
    fixed = robot.__dict__.setdefault("_ik_libraries", {})
    key = (solver.model.frames[solver.fid].name, tuple(solver.names[3:] if solver.planar else solver.names))
    if key in fixed:
        return fixed[key]
    model, data = robot.model, robot.data
    names = list(key[1])
    idx = np.array([robot.index(n) for n in names], dtype=int)
    lo = np.array([robot.limits(n)[0] for n in names])
    hi = np.array([robot.limits(n)[1] for n in names])
    rng = np.random.default_rng(LIBRARY_SEED)
    xs = rng.uniform(lo, hi, size=(LIBRARY_SIZE, len(names)))
    home = robot.profile.named_poses.get("home", {})
    xs[0] = [np.clip(home.get(n, 0.0), lo[i], hi[i]) for i, n in enumerate(names)]
    fid = robot.frame_id(key[0])
    ps = np.empty((LIBRARY_SIZE, 3))
    rs = np.empty((LIBRARY_SIZE, 3, 3))
    q = robot.neutral.copy()
    for i, x in enumerate(xs):
        q[idx] = x
        robot.apply_couplings(q)
        pin.forwardKinematics(model, data, q)
        m = pin.updateFramePlacement(model, data, fid)
        ps[i] = m.translation
        rs[i] = m.rotation
    lib = _Library(xs, ps, rs)
    fixed[key] = lib
    return lib


def _target_se3(target) -> pin.SE3:
    if isinstance(target, pin.SE3):
        return target
    t = np.asarray(target, dtype=float)
    if t.shape != (4, 4):
        raise RobotError("solve_ik: target must be a 4x4 homogeneous matrix (or a pinocchio.SE3)")
    (a, b, c, x), (d, e, f, y), (g, h, i, z) = t[:3].tolist()
    # orthonormal columns and det +1, checked on Python floats (cheaper than numpy on a 3x3)
    gram = (
        a * a + d * d + g * g - 1,
        b * b + e * e + h * h - 1,
        c * c + f * f + i * i - 1,
        a * b + d * e + g * h,
        a * c + d * f + g * i,
        b * c + e * f + h * i,
    )
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if not (max(map(abs, gram)) < 1e-6 and det > 0 and math.isfinite(x + y + z)):
        raise RobotError("solve_ik: the target's 3x3 block is not a rotation matrix (or it is not finite)")
    return pin.SE3(t[:3, :3].copy(), t[:3, 3].copy())


_EYE3 = np.eye(3)


def _yaw_of(rot: np.ndarray) -> float:
    return math.atan2(rot[1, 0], rot[0, 0])


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


try:  # the gufunc behind np.linalg.solve, without its per-call checks (3 us instead of 20 us on 6x6)
    from numpy.linalg import _umath_linalg

    _solve1 = _umath_linalg.solve1
    _solve1(np.eye(2), np.ones(2))
except (ImportError, AttributeError, TypeError):  # pragma: no cover - other numpy versions
    _solve1 = np.linalg.solve
try:
    _clip = np._core.umath.clip
    _clip(np.zeros(2), -np.ones(2), np.ones(2), out=np.zeros(2))
except (AttributeError, TypeError):  # pragma: no cover
    _clip = np.clip


class _Run:
    """One solve: the target, the options and the LM loop."""

    def __init__(
        self,
        solver: _Solver,
        target: pin.SE3,
        axis: np.ndarray | None,
        ptol: float,
        otol: float,
        damping: float,
        scale: np.ndarray | None = None,
    ) -> None:
        self.s = solver
        self.scale = scale  # per variable: steps are taken in x = scale * y, least squares in y
        self.target = target
        self.axis = axis
        self.ptol, self.otol = ptol, otol
        # iterate a little past the tolerance: LM converges quadratically, one more step costs ~25 us
        self.stop2 = min(0.1 * ptol, 0.1 * otol) ** 2
        self.damping = damping
        self.iterations = 0
        if axis is not None:
            self.v = target.rotation @ axis
            self.tp = target.translation.copy()

    def errors(self, q: np.ndarray) -> tuple[float, float]:
        """Exact position (m) and orientation (rad) errors at `q`."""
        s = self.s
        pin.forwardKinematics(s.model, s.data, q)
        m = pin.updateFramePlacement(s.model, s.data, s.fid)
        perr = float(np.linalg.norm(self.target.translation - m.translation))
        if self.axis is None:
            oerr = float(np.linalg.norm(pin.log3(m.rotation.T @ self.target.rotation)))
        else:
            oerr = math.acos(max(-1.0, min(1.0, float(np.dot(m.rotation @ self.axis, self.v)))))
        return perr, oerr

    def attempt(self, q: np.ndarray, budget: int) -> tuple[np.ndarray, float, float, bool]:
        """LM iterations from configuration `q` (modified); returns (q, perr, oerr, converged)."""
        s = self.s
        model, data, fid, lo, hi, S = s.model, s.data, s.fid, s.lo, s.hi, s.S
        cols, qsl = s.cols, s.qslice if s.qslice is not None else s.var
        couplings = s.couplings
        target, axis, stop2, lam0 = self.target, self.axis, self.stop2, self.damping
        x = q[qsl].copy()
        best = math.inf
        stall = 0
        computeJointJacobians, updateFramePlacement, getFrameJacobian = (
            pin.computeJointJacobians,
            pin.updateFramePlacement,
            pin.getFrameJacobian,
        )
        local = pin.LOCAL if axis is None else pin.LOCAL_WORLD_ALIGNED
        lo_list, hi_list = lo.tolist(), hi.tolist()
        scale = self.scale
        inner = np.inner
        if axis is not None:
            v0, v1, v2 = self.v.tolist()
            tp = self.tp
            A = np.empty((6, len(x)))
        for _ in range(budget):
            self.iterations += 1
            computeJointJacobians(model, data, q)
            m = updateFramePlacement(model, data, fid)
            J = getFrameJacobian(model, data, fid, local)
            J = J[:, cols] if cols is not None else J @ S
            if axis is None:
                imd = m.actInv(target)
                err = pin.log6(imd).vector
                e0, e1, e2_, e3, e4, e5 = err.tolist()
                e2 = e0 * e0 + e1 * e1 + e2_ * e2_ + e3 * e3 + e4 * e4 + e5 * e5
                if e2 < stop2:
                    perr = float(np.linalg.norm(imd.translation))
                    oerr = float(np.linalg.norm(err[3:]))
                    return q, perr, oerr, perr < self.ptol and oerr < self.otol
                A = pin.Jlog6(imd.inverse()) @ J if e2 > JLOG_BELOW else J
            else:
                u0, u1, u2 = (m.rotation @ axis).tolist()
                c0, c1, c2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
                sn = math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
                ang = math.atan2(sn, u0 * v0 + u1 * v1 + u2 * v2)
                if sn > 1e-12:
                    k = ang / sn
                    eo = (c0 * k, c1 * k, c2 * k)
                elif ang > 1.0:  # antiparallel: turn by pi about an axis orthogonal to u
                    w = (0.0, -u2, u1) if abs(u0) < 0.9 else (u2, 0.0, -u0)
                    k = math.pi / math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)
                    eo = (w[0] * k, w[1] * k, w[2] * k)
                else:
                    eo = (0.0, 0.0, 0.0)
                ep = tp - m.translation
                err = np.concatenate((ep, eo))
                p0, p1, p2 = ep.tolist()
                e2 = p0 * p0 + p1 * p1 + p2 * p2 + ang * ang
                if e2 < stop2:
                    perr = float(np.linalg.norm(ep))
                    return q, perr, ang, perr < self.ptol and ang < self.otol
                P = np.array(
                    (
                        (1 - u0 * u0, -u0 * u1, -u0 * u2),
                        (-u0 * u1, 1 - u1 * u1, -u1 * u2),
                        (-u0 * u2, -u1 * u2, 1 - u2 * u2),
                    )
                )
                A[:3] = J[:3]
                np.matmul(P, J[3:], out=A[3:])
            if e2 < best * 0.96:
                best, stall = e2, 0
            else:
                stall += 1
                if stall >= 5:
                    break
            lam = lam0 + LM_FACTOR * e2
            As = A if scale is None else A * scale  # the Jacobian in the scaled variables
            M = inner(As, As)  # A A^T
            M.flat[::7] += lam
            step = _solve1(M, err) @ As
            xn = x + (step if scale is None else step * scale)
            for v, a, b in zip(xn.tolist(), lo_list, hi_list, strict=True):  # cheaper than numpy on a few joints
                if v < a or v > b:
                    # active set: joints the step pushes past a limit stop there, the others take up the rest
                    xc = _clip(xn, lo, hi)
                    free = xc == xn
                    fixed = (xc - x) * ~free
                    rest = err - A @ fixed
                    As = As * free
                    M = inner(As, As)
                    M.flat[::7] += lam
                    step = _solve1(M, rest) @ As
                    xn = _clip(x + fixed + (step if scale is None else step * scale), lo, hi)
                    break
            x = xn
            q[qsl] = x
            for f, lead, mult, off in couplings:
                q[f] = mult * q[lead] + off
        perr, oerr = self.errors(q)
        return q, perr, oerr, perr < self.ptol and oerr < self.otol


def _library_distances(lib: _Library, target: pin.SE3, axis: np.ndarray | None) -> np.ndarray:
    """Squared feature distance (up to a constant) of every library pose to the target."""
    if axis is None:
        f = np.concatenate((target.translation, ROTATION_WEIGHT * target.rotation.ravel()))
        return lib.norms + lib.features @ f
    _, features, norms = lib.axis(axis)
    f = np.concatenate((target.translation, 2.0 * ROTATION_WEIGHT * (target.rotation @ axis)))
    return norms + features @ f


def _planar_seeds(
    lib: _Library, target: pin.SE3, axis: np.ndarray | None, base_seed: Pose2D, k: int, base_weight: float
) -> list[tuple[int, float, float, float]]:
    """Library entries and the base poses that would put them on the target: [(index, x, y, yaw)]."""
    pt = target.translation
    if axis is None:
        m = np.einsum("ij,nkj->nik", target.rotation, lib.r)  # R_t R_i^T
        tilt = 1.0 - m[:, 2, 2]
        yaw = np.arctan2(m[:, 1, 0], m[:, 0, 0])
    else:
        vt = target.rotation @ axis
        vi = lib.axis(axis)[0]
        tilt = (vi[:, 2] - vt[2]) ** 2
        ht = math.atan2(vt[1], vt[0])
        hi = np.arctan2(vi[:, 1], vi[:, 0])
        yaw = ht - hi
        # an axis that is (nearly) vertical does not fix the yaw: face the target instead
        vertical = (np.hypot(vi[:, 0], vi[:, 1]) < 0.2) | (math.hypot(vt[0], vt[1]) < 0.2)
        face = math.atan2(pt[1] - base_seed.y, pt[0] - base_seed.x) - np.arctan2(lib.p[:, 1], lib.p[:, 0])
        yaw = np.where(vertical, face, yaw)
    c, s = np.cos(yaw), np.sin(yaw)
    bx = pt[0] - (c * lib.p[:, 0] - s * lib.p[:, 1])
    by = pt[1] - (s * lib.p[:, 0] + c * lib.p[:, 1])
    dz = lib.p[:, 2] - pt[2]
    dist2 = (bx - base_seed.x) ** 2 + (by - base_seed.y) ** 2
    cost = dz**2 + 0.05 * tilt + base_weight * dist2
    k = min(k, len(cost))
    idx = np.argpartition(cost, k - 1)[:k]
    idx = idx[np.argsort(cost[idx])]
    return [(int(i), float(bx[i]), float(by[i]), float(yaw[i])) for i in idx]


def solve(
    robot: Robot,
    target,
    frame: str | None = None,
    seed: Mapping[str, float] | None = None,
    base: str = "fixed",
    free_axis: Sequence[float] | None = None,
    base_seed: Pose2D | None = None,
    *,
    joints: Sequence[str] | None = None,
    position_tolerance: float = 1e-3,
    orientation_tolerance: float = math.radians(1.0),
    max_iterations: int = 30,
    restarts: int = 8,
    base_bounds: Sequence[tuple[float, float]] | None = None,
    base_weight: float = 1.0,
    damping: float = 1e-6,
    random_seed: int = 0,
    joint_speeds: Mapping[str, float] | None = None,
    give_up_beyond: float | None = None,
) -> IKResult:
    """Joint values putting `frame` at `target`; see the module docstring.

    - `target`: 4x4 pose (or pinocchio.SE3) in the base frame (planar mode: in the frame of `base_seed`).
    - `frame`: a link or frame of the URDF; default the profile's grasp frame.
    - `seed`: joint values tried first (e.g. the current joint states); other joints that are not solved for
      keep their `seed` value (neutral when not given).
    - `free_axis`: unit vector in the target frame; rotation about it is free.
    - `joints`: the joints to solve for (default torso + arm planning groups).
    - `max_iterations`: LM iterations per attempt; `restarts`: random restarts after the seeded attempts.
    - `base_bounds`: ((xmin, xmax), (ymin, ymax), (yawmin, yawmax)) for the base in planar mode.
    - `base_weight`: how strongly planar seeds prefer base poses near `base_seed` (1/m^2).
    - `joint_speeds`: speed limits by joint name; with them each step moves the joints in proportion to their
      speed (least squares in time, not in joint units), so a slow lifting torso moves little when the arm can
      do the work. For short moves from the seed (straight-line paths); joints not named keep weight 1.
    - `give_up_beyond`: skip the random restarts when every attempt from the closed-form, caller's and library
      seeds ended farther than this (m) from the target: a target that far out of reach is out of reach for
      random starts too. For callers that try many candidate targets (placing spots, carry poses).
    Success means position error < `position_tolerance`, orientation error < `orientation_tolerance` and every
    joint within its limits (the solver never leaves them).
    """
    if base not in ("fixed", "planar"):
        raise RobotError(f"solve_ik: base must be 'fixed' or 'planar', not {base!r}")
    planar = base == "planar"
    frame = frame or robot.profile.grasp_frame
    joints = tuple(joints) if joints is not None else tuple(robot.group_joints)
    cache = robot.__dict__.setdefault("_ik_solvers", {})
    key = (frame, joints, planar)
    solver = cache.get(key)
    if solver is None:
        solver = _make_solver(robot, frame, joints, planar)
        solver.library = _library(robot, solver)
        cache[key] = solver
    tgt = _target_se3(target)
    axis = None
    if free_axis is not None:
        axis = np.asarray(free_axis, dtype=float)
        n = np.linalg.norm(axis)
        if axis.shape != (3,) or not n > 1e-9:
            raise RobotError("solve_ik: free_axis must be a non-zero 3-vector (in the target frame)")
        axis = axis / n
    if base_seed is None:
        base_seed = Pose2D(0.0, 0.0, 0.0)
    lo, hi = solver.lo, solver.hi
    solver_view = solver
    if planar and base_bounds is not None:
        bounds = np.asarray(base_bounds, dtype=float)
        if bounds.shape != (3, 2) or np.any(bounds[:, 0] > bounds[:, 1]):
            raise RobotError("solve_ik: base_bounds must be ((xmin, xmax), (ymin, ymax), (yawmin, yawmax))")
        lo, hi = lo.copy(), hi.copy()
        lo[:3], hi[:3] = bounds[:, 0], bounds[:, 1]
        solver_view = _with_limits(solver, lo, hi)

    # the configuration the non-variable joints keep
    n_base = 3 if planar else 0
    if seed or planar:
        q_base = np.zeros(solver.model.nq)
        q_base[n_base:] = robot.q_vector(seed) if seed else robot.neutral
        if planar:
            q_base[:3] = (base_seed.x, base_seed.y, base_seed.yaw)
    else:
        q_base = robot.neutral

    scale = None
    if joint_speeds:
        speeds = np.array([float(joint_speeds.get(n, 0.0)) for n in solver.names])
        top = float(speeds.max()) if speeds.size else 0.0
        if top > 0.0:
            scale = np.where(speeds > 0.0, speeds / top, 1.0)
    run = _Run(solver_view, tgt, axis, position_tolerance, orientation_tolerance, damping, scale)
    couplings = solver.couplings
    qsl = solver.qslice if solver.qslice is not None else solver.var
    best = None
    attempts = 0
    for x0 in _candidates(
        robot, solver, tgt, axis, seed, q_base, lo, hi, base_seed, base_weight, restarts, random_seed
    ):
        if x0 is RANDOM_RESTARTS_FOLLOW:
            if give_up_beyond is not None and best is not None and best[1] > give_up_beyond:
                break
            continue
        attempts += 1
        q = q_base.copy()
        q[qsl] = x0
        for f, lead, mult, off in couplings:
            q[f] = mult * q[lead] + off
        q, perr, oerr, ok = run.attempt(q, max_iterations)
        if best is None or perr + oerr < best[1] + best[2]:
            best = (q, perr, oerr, ok)
        if ok:
            break
    q, perr, oerr, ok = best
    ql = q.tolist()
    q_index = solver.q_index
    values = {n: ql[q_index[n]] for n in solver.names[n_base:]}
    for name in solver.followers:
        values[name] = ql[q_index[name]]
    pose = Pose2D(ql[0], ql[1], _wrap(ql[2])) if planar else None
    message = (
        ""
        if ok
        else (
            f"no solution within {position_tolerance * 1000:.1f} mm / "
            f"{math.degrees(orientation_tolerance):.1f} deg after {attempts} attempts "
            f"(best {perr * 1000:.1f} mm, {math.degrees(oerr):.1f} deg)"
        )
    )
    return IKResult(ok, values, perr, oerr, run.iterations, pose, attempts, message)


def _candidates(
    robot: Robot,
    solver: _Solver,
    tgt: pin.SE3,
    axis: np.ndarray | None,
    seed: Mapping[str, float] | None,
    q_base: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    base_seed: Pose2D,
    base_weight: float,
    restarts: int,
    random_seed: int,
):
    """Start configurations of the variables, best first: closed-form seeds (when the profile has them), the
    caller's seed, the nearest library entries, then the marker `RANDOM_RESTARTS_FOLLOW` and random ones."""
    if solver.seeder is not None and axis is None:
        exact = solver.seeder(tgt.homogeneous)
        if len(exact) > 1:  # closest to the caller's seed (or the neutral pose) first
            ref = q_base[solver.var].tolist()
            exact.sort(key=lambda x: sum((a - b) ** 2 for a, b in zip(x.tolist(), ref, strict=True)))
        yield from exact
    if seed:
        yield _clip(q_base[solver.var], lo, hi)
    lib = solver.library
    planar = solver.planar
    if planar:
        for i, bx, by, yaw in _planar_seeds(lib, tgt, axis, base_seed, LIBRARY_SEEDS, base_weight):
            yield _clip(np.concatenate(((bx, by, yaw), lib.x[i])), lo, hi)
    else:
        d = _library_distances(lib, tgt, axis)
        first = int(np.argmin(d))
        yield lib.x[first]
        k = min(LIBRARY_SEEDS, len(d))
        idx = np.argpartition(d, k - 1)[:k]
        for i in idx[np.argsort(d[idx])]:
            if i != first:
                yield lib.x[i]
    yield RANDOM_RESTARTS_FOLLOW
    rng = np.random.default_rng(random_seed)
    n_base = 3 if planar else 0
    arm_lo, arm_hi = solver.lo[n_base:], solver.hi[n_base:]
    for _ in range(restarts):
        x0 = rng.uniform(arm_lo, arm_hi)
        if planar:
            x0 = _clip(np.concatenate((_random_base(robot, solver, x0, tgt, base_seed, rng), x0)), lo, hi)
        yield x0


def _with_limits(solver: _Solver, lo: np.ndarray, hi: np.ndarray) -> _Solver:
    view = _Solver(**{k: getattr(solver, k) for k in solver.__dataclass_fields__})
    view.lo, view.hi = lo, hi
    return view


def _random_base(
    robot: Robot,
    solver: _Solver,
    x_arm: np.ndarray,
    target: pin.SE3,
    base_seed: Pose2D,
    rng: np.random.Generator,
) -> np.ndarray:
    """A base pose that brings the arm configuration `x_arm` near the target (yaw towards the target)."""
    names = solver.names[3:]
    q = robot.neutral.copy()
    for n, v in zip(names, x_arm, strict=True):
        q[robot.index(n)] = v
    robot.apply_couplings(q)
    pin.forwardKinematics(robot.model, robot.data, q)
    p = pin.updateFramePlacement(robot.model, robot.data, robot.frame_id(solver.model.frames[solver.fid].name))
    p = p.translation
    pt = target.translation
    yaw = math.atan2(pt[1] - base_seed.y, pt[0] - base_seed.x) - math.atan2(p[1], p[0]) + rng.normal(0, 0.3)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([pt[0] - (c * p[0] - s * p[1]), pt[1] - (s * p[0] + c * p[1]), yaw])
