"""Build a trial's world: the pybullet client, floor, table, dishwasher, objects, the robot, the sensor, the
referee and the arena map; `World.step` advances it all.

    world = build_world("hard", robot="hsr", seed=3)
    frame = world.body.camera.capture()
    world.step(0.1)
    world.referee.report(left_arena=False)
    world.close()

The arena (default scenario; map frame, metres): the table's front edge faces -x at x = 1.1 (top 0.75 m), the
dishwasher stands at (0.15, -1.8) with its door opening towards +y, the robot starts at (0.75, 1.3) facing -y.
Straight drives between `start`, `table`, `dishwasher` and `exit` are clear of the furniture; `dishwasher_side`
(for the tray and the upper rack) is clear to and from `start`, `table` and `exit`, but not from `dishwasher`
(the open door is in the way): go through `table`.
"""

from __future__ import annotations

import contextlib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p

from robots.body import ArenaMap, Pose2D, Region
from world import tableware
from world.dishwasher import Dishwasher, DishwasherState, build_dishwasher
from world.faults import FaultInjector, FaultsSpec, load_faults
from world.geometry import Mesh, Obstacle, box_mesh, rect_polygon, transform_polygon, yaw_quat
from world.referee import Referee, WorldObject
from world.scenario import Scenario, ScenarioError, TableFrame, layout, load_scenario
from world.sensor import Lighting, RGBDSensor, load_egl
from world.tableware import COLOURS, Material

PHYSICS_HZ = 240
DT = 1.0 / PHYSICS_HZ
TABLE_APPROACH = 0.35  # m between the table's front edge and the `table` base pose
SETTLE_MAX = 1.5  # s of physics at most to let the objects settle before the trial
FLOOR = Material(COLOURS["floor"], gloss=0.08, shininess=6.0)
LEG = 0.045


class _Clock:
    """The world's simulated time for the body (`now()`)."""

    def __init__(self, world: World) -> None:
        self._world = world

    def now(self) -> float:
        return self._world.time


@dataclass
class Furniture:
    """Static bodies of the arena."""

    floor: int
    table: int
    dishwasher: Dishwasher
    blocker: int | None = None

    def ids(self) -> list[int]:
        out = [self.floor, self.table, *self.dishwasher.body_ids()]
        return out + ([self.blocker] if self.blocker is not None else [])

    def names(self) -> dict[int, str]:
        """What each body is, for messages ("the held object 0.010 m from the lower_rack")."""
        d = self.dishwasher
        out = {self.floor: "floor", self.table: "table", d.body_id: "dishwasher", d.basket_id: "cutlery basket"}
        out.update({bid: name for name, bid in d.rack_ids.items()})
        if d.tray_id is not None:
            out[d.tray_id] = "tray"
        if self.blocker is not None:
            out[self.blocker] = "box left in the rack"
        return out


class World:
    """A built trial world. Skills get `body`, `robot` and `arena`; `referee` is for scoring only."""

    def __init__(
        self,
        client: int,
        scenario: Scenario,
        seed: int,
        egl: bool,
        furniture: Furniture,
        objects: list[WorldObject],
        sensor: RGBDSensor,
        faults: FaultInjector,
        arena: ArenaMap,
        obstacles: list[Obstacle],
    ) -> None:
        self.client = client
        self.scenario = scenario
        self.seed = seed
        self.egl = egl
        self.furniture = furniture
        self.objects = objects
        self.sensor = sensor
        self.faults = faults
        self.arena = arena
        self.obstacles = obstacles
        self.robot = None
        self.body = None
        self.spawned = None
        self.referee: Referee | None = None
        self._steps = 0
        self._pending = 0.0
        self._closed = False
        self._check_every = scenario.referee.check_every
        self._table_frame = TableFrame(scenario.table)

    @property
    def time(self) -> float:
        """Simulated seconds since the trial started."""
        return self._steps * DT

    @property
    def dishwasher(self) -> Dishwasher:
        return self.furniture.dishwasher

    def step(self, dt: float) -> None:
        """Advance the world by `dt` seconds: 240 Hz physics steps, the body's motions, faults and the referee."""
        if dt < 0:
            raise ValueError("dt must be >= 0")
        self._pending += dt
        n = int(self._pending * PHYSICS_HZ + 1e-6)
        self._pending -= n * DT
        body, referee, client = self.body, self.referee, self.client
        every = self._check_every
        for _ in range(n):
            if body is not None:
                body.pre_step(DT)
            p.stepSimulation(physicsClientId=client)
            self._steps += 1
            if self._steps % every == 0:
                self.faults.on_step(self)
                if referee is not None:
                    referee.check(self.time)

    def observer_image(self, width: int = 640, height: int = 480) -> np.ndarray:
        """A view of the table and the dishwasher from a corner of the room (for people, not for skills)."""
        t = self.scenario.table.pose
        d = self.scenario.dishwasher.pose
        target = ((t.x + d.x) / 2, (t.y + d.y) / 2, 0.45)
        eye = (target[0] - 2.0, target[1] + 1.9, 2.3)
        return self.sensor.observer(eye, target, width, height)

    def on_table_xy(self, position, margin: float = 0.0) -> bool:
        """Whether a map-frame point lies over the table top, `margin` m inside its edges."""
        frame = self._table_frame
        x, y = frame.from_world(position[0], position[1])
        return abs(x) <= frame.depth / 2 - margin and abs(y) <= frame.width / 2 - margin

    def object_by_id(self, object_id: str) -> WorldObject:
        for o in self.objects:
            if o.id == object_id:
                return o
        raise KeyError(object_id)

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if not self._closed:
            self._closed = True
            _disconnect(self.client)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


# ----------------------------------------------------------------------------------------------------------------


_egl_owner: int | None = None  # the one live client that holds the EGL plugin


def _connect(gui: bool) -> tuple[int, bool]:
    """A physics client with the fastest renderer that works: EGL if its plugin loads, else TinyRenderer.

    The EGL plugin keeps one OpenGL context per process: when a client that loaded it disconnects, rendering
    in any other client that loaded it crashes. So only one live world at a time renders with EGL; worlds built
    while it lives use TinyRenderer (the sensor model gives the same images with either).
    DISHWASHER_RENDERER=tiny forces TinyRenderer (=egl insists on EGL and fails without it).
    """
    global _egl_owner
    if gui:
        return p.connect(p.GUI), True
    client = p.connect(p.DIRECT)
    choice = os.environ.get("DISHWASHER_RENDERER", "auto").lower()
    egl = False
    if choice == "egl" and _egl_owner is not None:
        p.disconnect(client)
        raise RuntimeError("DISHWASHER_RENDERER=egl but another live world already renders with EGL")
    if choice != "tiny" and _egl_owner is None:
        from world.robot_spawn import quiet_c_output

        with quiet_c_output():
            egl = load_egl(client)
        if choice == "egl" and not egl:
            p.disconnect(client)
            raise RuntimeError("DISHWASHER_RENDERER=egl but the EGL renderer plugin does not load here")
        if egl:
            _egl_owner = client
    return client, egl


def _disconnect(client: int) -> None:
    """Disconnect a client (quietly: EGL says goodbye on C stdout) and free the EGL slot it held."""
    global _egl_owner
    from world.robot_spawn import quiet_c_output

    with contextlib.suppress(Exception), quiet_c_output():
        p.disconnect(client)
    if _egl_owner == client:
        _egl_owner = None


def build_floor_and_table(client: int, scenario: Scenario) -> tuple[int, int]:
    """The floor (a plane) and the table (a top on four legs, one colour)."""
    floor_mesh = box_mesh((8.0, 8.0, 0.001)).transformed((0.0, 0.0, -0.001))  # its top is the floor, z = 0
    floor_vis = p.createVisualShape(
        p.GEOM_MESH, fileName=floor_mesh.write_obj("floor"), rgbaColor=FLOOR.rgba, physicsClientId=client
    )
    # Static furniture as plain rigid bodies (maximal coordinates): a sleeping object resting on a static rigid
    # body costs nothing per step, on a static multibody it is collision-checked every step (~6 us per object).
    floor = p.createMultiBody(
        0,
        p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client),
        floor_vis,
        basePosition=(0.0, 0.0, 0.0),
        useMaximalCoordinates=True,
        physicsClientId=client,
    )
    p.changeVisualShape(floor, -1, rgbaColor=FLOOR.rgba, physicsClientId=client)
    spec = scenario.table
    depth, width = spec.size
    h, t = spec.height, spec.thickness
    halves = [[depth / 2, width / 2, t / 2]]
    frames = [[0.0, 0.0, h - t / 2]]
    for sx in (-1, 1):
        for sy in (-1, 1):
            halves.append([LEG / 2, LEG / 2, (h - t) / 2])
            frames.append([sx * (depth / 2 - LEG), sy * (width / 2 - LEG), (h - t) / 2])
    col = p.createCollisionShapeArray(
        [p.GEOM_BOX] * 5, halfExtents=halves, collisionFramePositions=frames, physicsClientId=client
    )
    mesh = Mesh.merge([box_mesh(hh).transformed(f) for hh, f in zip(halves, frames, strict=True)])
    material = Material(tableware.resolve_colour(spec.colour), gloss=0.15, shininess=12.0)
    vis = p.createVisualShape(
        p.GEOM_MESH, fileName=mesh.write_obj("table"), rgbaColor=material.rgba, physicsClientId=client
    )
    table = p.createMultiBody(
        0,
        col,
        vis,
        basePosition=(spec.pose.x, spec.pose.y, 0.0),
        baseOrientation=yaw_quat(spec.pose.yaw),
        useMaximalCoordinates=True,
        physicsClientId=client,
    )
    p.changeDynamics(table, -1, lateralFriction=0.6, physicsClientId=client)
    return floor, table


def spawn_objects(
    client: int, scenario: Scenario, seed: int, faults: FaultsSpec | None, rng: np.random.Generator | None = None
) -> list[WorldObject]:
    """Lay the scenario's objects out for `seed` and create them resting on the table."""
    unreachable = None
    if faults is not None and faults.unreachable is not None:
        unreachable = (faults.unreachable.object, faults.unreachable.depth)
    placements = layout(scenario, seed, unreachable=unreachable, rng=rng)
    frame = TableFrame(scenario.table)
    table_yaw = scenario.table.pose.yaw
    out = []
    for pl in placements:
        m = tableware.model(pl.kind)
        com = m.com
        yaw = table_yaw + pl.yaw
        c, s = math.cos(yaw), math.sin(yaw)
        wx, wy = frame.to_world(pl.x, pl.y)
        pos = (wx + c * com[0] - s * com[1], wy + s * com[0] + c * com[1], scenario.table.height + com[2] + 5e-4)
        body = tableware.spawn(client, pl.kind, pl.albedo, pos, yaw)
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client)
        out.append(WorldObject(pl.id, pl.kind, pl.object_class, pl.colour, body, m.material(pl.albedo)))
    return out


def settle(client: int, objects: list[WorldObject], max_time: float = SETTLE_MAX) -> float:
    """Step physics until every object is still (or `max_time` passes); returns the time it took."""
    for k in range(int(max_time * PHYSICS_HZ)):
        p.stepSimulation(physicsClientId=client)
        if k % 12 == 11 and all(
            math.hypot(*p.getBaseVelocity(o.body_id, physicsClientId=client)[0]) < 2e-3 for o in objects
        ):
            return (k + 1) * DT
    return max_time


def _blocker(client: int, region: Region) -> int:
    """A box filling most of a placing region (a pot left in the rack: the 'blocked_rack' fault)."""
    half = [region.size[0] * 0.4, region.size[1] * 0.4, min(region.size[2], 0.12) / 2]
    pos = (region.center[0], region.center[1], region.center[2] - region.size[2] / 2 + half[2] + 0.001)
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=client)
    vis = p.createVisualShape(
        p.GEOM_MESH,
        fileName=box_mesh(half).write_obj("blocker"),
        rgbaColor=[0.35, 0.22, 0.12, 1.0],
        physicsClientId=client,
    )
    return p.createMultiBody(0, col, vis, basePosition=pos, useMaximalCoordinates=True, physicsClientId=client)


def _table_obstacle(scenario: Scenario, table_id: int) -> Obstacle:
    spec = scenario.table
    poly = transform_polygon(
        rect_polygon(-spec.size[0] / 2, spec.size[0] / 2, -spec.size[1] / 2, spec.size[1] / 2),
        spec.pose.x,
        spec.pose.y,
        spec.pose.yaw,
    )
    return Obstacle("table", table_id, tuple((float(a), float(b)) for a, b in poly), (0.0, spec.height))


def arena_map(scenario: Scenario, dishwasher: Dishwasher) -> ArenaMap:
    """What a team knows of the arena: named base poses, the table, the placing regions, the keep-out areas."""
    spec = scenario.table
    frame = TableFrame(spec)
    tx, ty = frame.to_world(-spec.size[0] / 2 - TABLE_APPROACH, 0.0)
    places = {
        "start": Pose2D(scenario.places.start.x, scenario.places.start.y, scenario.places.start.yaw),
        "table": Pose2D(round(tx, 4), round(ty, 4), spec.pose.yaw),
        **dishwasher.places,
        "exit": Pose2D(scenario.places.exit.x, scenario.places.exit.y, scenario.places.exit.yaw),
    }
    return ArenaMap(
        places=places,
        table_height=spec.height,
        table_center=(spec.pose.x, spec.pose.y),
        table_size=(spec.size[0], spec.size[1]),
        table_yaw=spec.pose.yaw,
        placing_regions=dict(dishwasher.placing_regions),
        keep_out={o.name: tuple(o.footprint) for o in dishwasher.obstacles()},
    )


def build_world(
    scenario: str | Path | Scenario | None = None,
    robot: str | None = "hsr",
    seed: int = 0,
    faults: Any = None,
    gui: bool = False,
    start: str | Pose2D | None = None,
) -> World:
    """Build a trial world.

    `scenario`: a Scenario, a path, a shipped name ('pgdc2018', 'hard') or None (pgdc2018). `robot`: a robot
    name for `robots.load_robot`, or None for a world without a robot. `faults`: a FaultsSpec, a mapping or a
    YAML path; it replaces the scenario's `faults`. `start`: the robot's start (a place name or a pose; the
    scenario's `start` by default). Raises ScenarioError on bad input.
    """
    sc = load_scenario(scenario)
    fault_spec = load_faults(faults) if faults is not None else sc.faults
    seeds = np.random.SeedSequence([int(seed), 0xD15C]).spawn(4)
    layout_rng, sensor_rng, fault_rng, body_rng = (np.random.default_rng(s) for s in seeds)
    robot_model = None
    if robot is not None:
        from robots import RobotError, load_robot

        try:
            robot_model = load_robot(robot)
        except RobotError as exc:
            raise ScenarioError(str(exc)) from None
    client, egl = _connect(gui)
    try:
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        p.setPhysicsEngineParameter(fixedTimeStep=DT, physicsClientId=client)
        if gui:
            p.configureDebugVisualizer(p.COV_ENABLE_GUI, 0, physicsClientId=client)
        floor, table = build_floor_and_table(client, sc)
        dw_spec = sc.dishwasher
        dw_pose = Pose2D(dw_spec.pose.x, dw_spec.pose.y, dw_spec.pose.yaw)
        dishwasher = build_dishwasher(
            client,
            dw_pose,
            DishwasherState(
                door_open=dw_spec.door == "open",
                lower_out=dw_spec.lower == "out",
                upper_out=dw_spec.upper == "out",
                basket_in=dw_spec.basket,
                tray=dw_spec.tray,
            ),
        )
        furniture = Furniture(floor, table, dishwasher)
        injector = FaultInjector(fault_spec, fault_rng)
        if fault_spec is not None and fault_spec.blocked_rack is not None:
            region = dishwasher.placing_regions.get(fault_spec.blocked_rack)
            if region is None:
                raise ScenarioError(
                    f"faults.blocked_rack: this dishwasher has no {fault_spec.blocked_rack!r} "
                    f"(it has {', '.join(dishwasher.placing_regions)})"
                )
            furniture.blocker = _blocker(client, region)
            injector.note_build("blocked_rack", region=fault_spec.blocked_rack)
        objects = spawn_objects(client, sc, seed, fault_spec, rng=layout_rng)
        if fault_spec is not None and fault_spec.unreachable is not None:
            injector.note_build("unreachable", depth=fault_spec.unreachable.depth)
        settle(client, objects)
        for obj in objects:  # resting objects sleep until something touches them (much cheaper to step)
            p.changeDynamics(obj.body_id, -1, activationState=p.ACTIVATION_STATE_SLEEP, physicsClientId=client)

        camera = robot_model.profile.camera if robot_model is not None else None
        params = sc.sensor.resolve(camera.sensor if camera else "", camera.depth_range if camera else None)
        light = sc.lighting
        lighting = Lighting(
            tuple(light.position), light.intensity, light.ambient, light.colour_temperature, light.specular
        )
        sensor = RGBDSensor(
            client, params, lighting, sensor_rng, egl, variation=light.variation.model_dump(), faults=injector
        )
        sensor.set_material(floor, -1, FLOOR)
        sensor.set_material(table, -1, Material(tableware.resolve_colour(sc.table.colour), 0.15, 12.0))
        for key, material in dishwasher.materials.items():
            sensor.set_material(*key, material)
        for obj in objects:
            sensor.set_material(obj.body_id, -1, obj.material)

        obstacles = [_table_obstacle(sc, table), *dishwasher.obstacles()]
        world = World(
            client, sc, int(seed), egl, furniture, objects, sensor, injector, arena_map(sc, dishwasher), obstacles
        )
        if robot_model is not None:
            _add_robot(world, robot_model, start, body_rng)
        world.referee = Referee(world)
        injector.attach(world)
        return world
    except BaseException:
        _disconnect(client)
        raise


def _add_robot(world: World, robot, start: str | Pose2D | None, rng: np.random.Generator) -> None:
    """Spawn the robot at its start and give it its simulated body."""
    from world.robot_spawn import spawn_robot
    from world.sim_body import SimBody

    if start is None:
        start = "start"
    if isinstance(start, str):
        if start not in world.arena.places:
            raise ScenarioError(f"start: no place {start!r}; places are {', '.join(world.arena.places)}")
        start = world.arena.places[start]
    spawned = spawn_robot(world.client, robot, start)
    world.robot = robot
    world.spawned = spawned
    world.body = SimBody(
        world.client,
        robot,
        spawned,
        world.sensor,
        _Clock(world),
        world.furniture.ids()[1:],
        rng,
        world.faults,
        ignore_grasp=[world.furniture.floor],
        obstacle_names=world.furniture.names(),
    )
    world.sensor.invalidate()
