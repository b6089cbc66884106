"""mstep: trajectory-free reactive stepping of humanoids with momentum control.

The C++ core (Choi, Lee, Jin & Lee's reactive stepping on Lee & Goswami's
momentum controller, in MuJoCo) from Python, sharing one libmujoco with the
``mujoco`` package.

Run a push and read the result::

    import mstep
    result = mstep.push(force=120, duration=0.5, heading_deg=0)
    result.summary.recovered, [s.length for s in result.summary.steps]
    result.log["com_x"]             # NumPy arrays, named like log.csv's columns

Or drive your own MuJoCo loop::

    model = mujoco.MjModel.from_xml_path(mstep.load_robot().mjcf_path)
    data = mujoco.MjData(model)
    controller = mstep.Controller(model, data)
    controller.reset()              # the standing pose
    for _ in range(round(5 / model.opt.timestep)):  # 5 s, in steps as mstep counts
        controller.step()           # writes data.ctrl
        mujoco.mj_step(model, data)

Bad input raises ``ValueError`` or ``FileNotFoundError`` with a one-line message
naming the file or argument and the key, as the command line's do.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers
import operator
import os
import socket
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence, Union

import numpy as np

import mujoco as _mujoco  # loads the libmujoco that the extension links

try:
    from . import _core
except ImportError as e:
    # The extension links libmujoco.so.<release it was built with>, beside the
    # mujoco package: after that package changes release the library is gone.
    raise ImportError(
        f"mstep's C++ core does not load with the mujoco package {_mujoco.__version__} "
        f"({e}); it links the libmujoco of the MuJoCo it was built with: reinstall mstep"
    ) from e

__all__ = [
    "Box",
    "Controller",
    "ControllerConfig",
    "Log",
    "Push",
    "Referee",
    "Result",
    "Robot",
    "Scenario",
    "Step",
    "Summary",
    "Telemetry",
    "Envelope",
    "Tuning",
    "gain_candidates",
    "data_dir",
    "load_config",
    "load_robot",
    "log_columns",
    "mujoco_version",
    "push",
    "render",
    "run",
    "sweep",
    "sweep_controller",
    "tune",
]

__version__ = "0.2.0"

PathLike = Union[str, "os.PathLike[str]"]

_PACKAGE_DATA = Path(__file__).resolve().parent / "data"
if _PACKAGE_DATA.is_dir():
    _core.set_data_dir(str(_PACKAGE_DATA))

if _core.mujoco_version() != _mujoco.__version__:
    raise ImportError(
        f"mstep was built against MuJoCo {_core.mujoco_header_version()}, which reports "
        f"{_core.mujoco_version()}, but the mujoco package is {_mujoco.__version__}; "
        "reinstall mstep"
    )


def mujoco_version() -> str:
    """The version of the libmujoco that mstep's C++ core runs on."""
    return _core.mujoco_version()


def data_dir() -> Path:
    """Where mstep's models, controller configs, scenarios and plot scripts lie."""
    return Path(_core.data_dir())


def log_columns() -> list[str]:
    """The columns of a run's log, in order, as in ``log.csv``."""
    return list(_core.log_columns())


def _path(p: PathLike | None) -> str:
    return "" if p is None else os.fspath(p)


# ----------------------------------------------------------------- configs


class ControllerConfig:
    """The controller's gains and thresholds (``config/paper.yaml``'s keys).

    Made by :func:`load_config`. Immutable; :meth:`with_values` gives a copy
    with keys replaced.
    """

    def __init__(self, path: str, overrides: Mapping[str, Any] | None = None,
                 where: str = "load_config: overrides") -> None:
        self._path = path
        self._overrides = dict(overrides or {})
        items = [(key, _yaml_value(key, value)) for key, value in self._overrides.items()]
        self._config = _core.load_config(path, items, where)

    @property
    def path(self) -> Path:
        """The file the config was loaded from."""
        return Path(self._path or _core.default_controller_path())

    @property
    def overrides(self) -> dict[str, Any]:
        """The keys replaced in the file's values."""
        return dict(self._overrides)

    def with_values(self, values: Mapping[str, Any]) -> "ControllerConfig":
        """A copy with dotted keys replaced, e.g. ``{"stepping.alpha": 0.6}``."""
        return ControllerConfig(self._path, {**self._overrides, **values}, "with_values")

    def to_yaml(self, robot: "Robot | None" = None) -> str:
        """The whole config as YAML, every key with its value.

        With ``robot``: the values its controller runs with, each time, rate
        and stiffness scaled by :meth:`time_scale` (the robot's own gains, in
        its description's ``controller:``, are not applied here).
        """
        if robot is None:
            return self._config.to_yaml()
        return self._config.scaled_to_yaml(robot.standing_com_height)

    def time_scale(self, robot: "Robot") -> float:
        """√(z / reference_com_height) for a robot whose CoM stands z high,
        rounded to a thousandth: its controller takes each time of the file
        times this, each rate divided by it, each stiffness by its square
        (1.0 for humanoid56, or with ``reference_com_height`` 0)."""
        return self._config.time_scale(robot.standing_com_height)

    def __repr__(self) -> str:
        return f"ControllerConfig({str(self.path)!r}, overrides={self._overrides!r})"


class _YamlText(str):
    """A gain's value as a scenario file gives it (a mapping, say): passed on as it is."""


def _from_yaml_text(text: str) -> Any:
    try:
        return json.loads(text)  # numbers, booleans and lists, as the YAML flow writes them
    except ValueError:
        return _YamlText(text)


def _gain_items(gains: Mapping[str, Any] | None) -> list[tuple[str, str]]:
    if gains is None:
        return []
    if not isinstance(gains, Mapping):
        raise TypeError(f"gains: expected a mapping of dotted keys to values, got {gains!r}")
    return [(str(key), _yaml_value(str(key), value)) for key, value in gains.items()]


def _yaml_value(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float, np.integer, np.floating)):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"{key}: expected a finite number, got {value!r}")
        return repr(v)
    if isinstance(value, _YamlText):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, Mapping):  # a group of gains: {"d_l": 5, "d_k": 20}
        return "{" + ", ".join(f"{k}: {_yaml_value(f'{key}.{k}', v)}"
                               for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_yaml_value(key, v) for v in value) + "]"
    raise ValueError(f"{key}: expected a number, a bool, a string, a list or a mapping, got "
                     f"{value!r}")


def load_config(path: PathLike | None = None, overrides: Mapping[str, Any] | None = None
                ) -> ControllerConfig:
    """Loads a controller config (default: the paper's, ``config/paper.yaml``).

    ``overrides`` replaces dotted keys: ``{"stepping.alpha": 0.6}``. Unknown
    keys and bad values raise ``ValueError``; a missing file ``FileNotFoundError``.
    """
    return ControllerConfig(_path(path), overrides)


# ------------------------------------------------------------------ robots


@dataclass(frozen=True)
class Foot:
    """One foot of a robot description: its body and sole rectangle."""

    body: str
    sole_center: np.ndarray  # in the foot body's frame (m)
    sole_size: np.ndarray  # length along the sole frame's x, width along its y (m)
    # The sole frame (x forward, z up, standing) in the foot body's frame.
    sole_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    sole_source: str = "given"  # "given", or the geoms it was found from
    bodies: tuple[str, ...] = ()  # every body of the foot, the foot body first
    # The joints below the knee that roll the sole; () for a pitch-only ankle,
    # whose sole lies flat only with the leg upright in the frontal plane.
    ankle_roll_joints: tuple[str, ...] = ()
    # The joints the foot body carries (toes), held at the standing pose by a
    # servo (``tasks.toe_give``); neither the leg's nor the upper body's.
    toe_joints: tuple[str, ...] = ()
    # Where the ankle's motors hold the CoP, along the sole frame's x and y:
    # the point about which the joints below the knee turn the sole (from the
    # sole centre, m) and their torque limit over their lever (N m; inf where
    # none turns it so). Under a vertical load W the CoP is held within
    # ankle_torque / W of ankle_pivot (``contact.ankle_cop_limit`` plans so).
    ankle_pivot: np.ndarray = field(default_factory=lambda: np.zeros(2))
    ankle_torque: np.ndarray = field(default_factory=lambda: np.full(2, np.inf))


class Robot:
    """A robot description (``models/*.yaml``) and the MJCF it names, loaded."""

    def __init__(self, core: Any) -> None:
        self._core = core

    @property
    def description_path(self) -> Path:
        return Path(self._core.description_path)

    @property
    def mjcf_path(self) -> Path:
        """The MJCF file. mstep may change the model as it loads it (servos turned into
        motors, a floor added): ``make_model()`` gives the model it runs."""
        return Path(self._core.mjcf_path)

    @property
    def mjcf_xml(self) -> str:
        """The MJCF of the model mstep runs, its asset folders absolute, to read or save.

        For a loop of your own use ``make_model()``: compiled from this text, the model
        differs from mstep's in the last digits."""
        return _core.robot_mjcf_xml(str(self.description_path))

    def make_model(self) -> _mujoco.MjModel:
        """The model mstep runs, as a ``mujoco.MjModel``: for ``Controller`` in your loop.

        The very numbers of mstep's own model, bit for bit (it comes as MuJoCo's binary
        model file; compiled from ``mjcf_xml`` instead, a keyframe would be rounded to the
        6 digits MuJoCo writes it with)."""
        mjb = _core.robot_model_mjb(str(self.description_path))
        return _mujoco.MjModel.from_binary_path("mstep_robot.mjb", {"mstep_robot.mjb": mjb})

    def sole_reach(self, samples: int = 20000, climbs: int = 5, iterations: int = 2000,
                   seed: int = 0) -> dict[str, dict[str, float]]:
        """How far each sole reaches sideways, the pelvis and the other leg as they stand.

        ``{"left": {"across": ..., "outward": ...}, "right": ...}`` in metres, from
        the other sole's centre: ``across`` past it (more than 0 and the legs can
        cross with the pelvis level, as the paper's crossover step asks),
        ``outward`` the other way (how far apart the soles can be). The sole stays
        within 2 cm of its standing height and 0.15 rad of flat, each joint in its
        range. A search (``samples`` random poses, the best ``climbs`` hill-climbed
        for ``iterations``, from ``seed``), so a bound from below; ``mstep check``
        prints it.
        """
        left, right = self._core.sole_reach(samples, climbs, iterations, seed)
        return {"left": dict(left), "right": dict(right)}

    @property
    def sole_friction(self) -> float:
        """The least sliding friction MuJoCo gives a foot's geom on the floor, as the MJCF's
        geoms, contact pairs and priorities combine (-1: none touches it). The plan's friction
        pyramid is the gains' ``contact.friction``, not this."""
        return self._core.sole_friction

    @property
    def hip_width(self) -> float:
        """Between the two hip joints, standing (m)."""
        return self._core.hip_width

    @property
    def pelvis_axes(self) -> np.ndarray:
        """The pelvis frame's axes that point the robot's forward, left and up, as columns
        (3 x 3): the identity for a frame x forward, z up."""
        return np.array(self._core.pelvis_axes)

    @property
    def trunk_axes(self) -> np.ndarray:
        """The trunk frame's axes that point forward, left and up, as ``pelvis_axes``."""
        return np.array(self._core.trunk_axes)

    @property
    def turned(self) -> float:
        """How far the reference pose was turned about the vertical to face +x (rad): 0 for
        a robot that faces +x in it."""
        return self._core.turned

    @property
    def stood_up(self) -> float:
        """How far a robot lying in the model's pose was turned to stand it up (rad)."""
        return self._core.stood_up

    @property
    def floor_moved(self) -> float:
        """How far the world was moved up to bring its floor to z = 0 (m): the MJCF as mstep
        runs it (``mjcf_xml``, ``make_model``) has it there."""
        return self._core.floor_moved

    @property
    def default_stance(self) -> np.ndarray:
        """The left sole's centre minus the right's, standing, on the floor (m)."""
        return np.array(self._core.default_stance)

    @property
    def default_pose_source(self) -> str:
        """Where the standing pose comes from: a keyframe, a stand_pose file, or computed."""
        return self._core.default_pose_source

    @property
    def converted_actuators(self) -> list[str]:
        """The servos mstep turned into torque motors, with their limits."""
        return list(self._core.converted_actuators)

    @property
    def unactuated_joints(self) -> list[str]:
        """Robot joints no actuator drives: they stay passive, planned at zero torque."""
        return list(self._core.unactuated_joints)

    @property
    def waist_joints(self) -> list[str]:
        """Upper-body joints between the pelvis and the legs (a pelvis above a waist):
        held by the pose task, left out of the upright angular momentum."""
        return list(self._core.waist_joints)

    @property
    def equality_constraints(self) -> list[str]:
        """Equality constraints on the robot, as "NAME (TYPE: OBJECTS)": MuJoCo enforces them,
        the controller plans without them."""
        return list(self._core.equality_constraints)

    @property
    def mass(self) -> float:
        return self._core.mass

    @property
    def nv(self) -> int:
        """The robot's dofs (free joint included)."""
        return self._core.nv

    @property
    def nu(self) -> int:
        return self._core.nu

    @property
    def default_qpos(self) -> np.ndarray:
        """The standing pose (see ``default_pose_source``)."""
        return np.asarray(self._core.default_qpos)

    @property
    def standing_com_height(self) -> float:
        return self._core.standing_com_height

    @property
    def leg_length(self) -> float:
        """Hip joint to sole centre, leg straight (m)."""
        return self._core.leg_length

    def check(self) -> str:
        """What ``mstep check`` prints for this description: the bodies, soles, knees and
        motors found, the legs' reach and speed, warnings, and the stepping lengths and
        times the gains file gives the robot."""
        return self._core.check()

    @property
    def damped_speed_limit(self) -> np.ndarray:
        """Per dof (nv), the speed (rad/s) at which the joint's MJCF damping takes its
        whole torque limit: its motor at the limit turns it no faster. ``inf`` for an
        undamped joint and for the free root (its first six)."""
        return np.asarray(self._core.damped_speed_limit)

    @property
    def pelvis(self) -> str:
        return self._core.pelvis

    @property
    def trunk(self) -> str:
        return self._core.trunk

    @property
    def feet(self) -> tuple[Foot, Foot]:
        """(left, right)."""
        left, right = (Foot(f["body"], np.asarray(f["sole_center"]), np.asarray(f["sole_size"]),
                            np.asarray(f["sole_rotation"]), f["sole_source"], tuple(f["bodies"]),
                            tuple(f["ankle_roll_joints"]), tuple(f["toe_joints"]),
                            np.asarray(f["ankle_pivot"]), np.asarray(f["ankle_torque"]))
                       for f in self._core.feet)
        return left, right

    def __repr__(self) -> str:
        return (f"Robot({str(self.description_path)!r}, mass={self.mass:.2f} kg, nv={self.nv}, "
                f"nu={self.nu})")


def load_robot(path: PathLike | None = None) -> Robot:
    """Loads a robot description (default: ``models/humanoid56.yaml``)."""
    return Robot(_core.load_robot(_path(path) or _core.default_robot_path()))


# --------------------------------------------------------------- scenarios


@dataclass
class Push:
    """A horizontal force on a body, held for a while."""

    force: float  # N
    duration: float  # s
    heading_deg: float = 0.0  # the robot's frame at the start: 0 forward (+x), 90 its left
    time: float = 1.0  # start (s)
    body: str = ""  # empty: the robot's trunk
    point: Sequence[float] = (0.0, 0.0, 0.0)  # in the body's frame (m)

    def _to_core(self) -> Any:
        p = _core.Push()
        p.time, p.duration, p.force = float(self.time), float(self.duration), float(self.force)
        p.heading_deg, p.body = float(self.heading_deg), self.body
        p.point = np.asarray(self.point, dtype=float).reshape(3)
        return p

    @staticmethod
    def _from_core(p: Any) -> "Push":
        return Push(p.force, p.duration, p.heading_deg, p.time, p.body, tuple(p.point))


@dataclass
class Box:
    """A rigid box thrown at the trunk: released 1 m before it, aimed to hit it."""

    time: float  # release (s)
    mass: float = 3.0  # kg
    size: Sequence[float] = (0.2, 0.2, 0.2)  # edge lengths (m)
    speed: float = 5.0  # m/s
    heading_deg: float = 0.0  # direction of travel; 180 flies toward -x
    height: float = 1.1  # release and impact height (m)

    def _to_core(self) -> Any:
        b = _core.Box()
        b.time, b.mass, b.speed = float(self.time), float(self.mass), float(self.speed)
        b.size = np.asarray(self.size, dtype=float).reshape(3)
        b.heading_deg, b.height = float(self.heading_deg), float(self.height)
        return b

    @staticmethod
    def _from_core(b: Any) -> "Box":
        return Box(b.time, b.mass, tuple(b.size), b.speed, b.heading_deg, b.height)


@dataclass
class Scenario:
    """What a run does: the robot, the controller, pushes and boxes, options.

    The same as a scenario YAML file (:meth:`load` reads one). ``robot`` and
    ``controller`` are file paths; ``None`` means the defaults. ``gains`` sets
    gains for this run by the gains file's dotted keys, e.g.
    ``{"stepping.leg_use": 1.0}`` or a group, ``{"stepping.trigger": {"d_l": 5}}``:
    over the file and over the robot's own gains (a scenario file's ``gains:``
    mapping).
    """

    sim_time: float = 5.0
    pushes: list[Push] = field(default_factory=list)
    boxes: list[Box] = field(default_factory=list)
    robot: PathLike | None = None
    controller: PathLike | None = None
    stepping: bool = True
    collision_avoidance: bool = True
    priority: str | None = None  # postural balance: "linear" or "angular"; None: the config's
    gains: Mapping[str, Any] = field(default_factory=dict)

    @staticmethod
    def load(path: PathLike) -> "Scenario":
        """Reads a scenario YAML file (paths in it are relative to it)."""
        return Scenario._load(path, check_files=True)

    @staticmethod
    def _load(path: PathLike, check_files: bool) -> "Scenario":
        s = _core.load_scenario(os.fspath(path), check_files)
        return Scenario(
            sim_time=s.sim_time,
            pushes=[Push._from_core(p) for p in s.pushes],
            boxes=[Box._from_core(b) for b in s.boxes],
            robot=s.robot,
            controller=s.controller,
            stepping=s.stepping,
            collision_avoidance=s.collision_avoidance,
            priority=s.priority or None,
            gains={key: _from_yaml_text(text) for key, text in s.gains},
        )

    def to_yaml(self) -> str:
        """The scenario as YAML, in the scenario file format."""
        return self._to_core().to_yaml()

    def _to_core(self, name: str = "scenario") -> Any:
        s = _core.Scenario()
        # Absolute, so the scenario.yaml a run writes runs again from its folder.
        s.robot = os.path.abspath(_path(self.robot) or _core.default_robot_path())
        s.controller = os.path.abspath(_path(self.controller) or _core.default_controller_path())
        s.sim_time = float(self.sim_time)
        s.pushes = [p._to_core() for p in self.pushes]
        s.boxes = [b._to_core() for b in self.boxes]
        s.stepping = bool(self.stepping)
        s.collision_avoidance = bool(self.collision_avoidance)
        s.priority = self.priority or ""
        s.gains = _gain_items(self.gains)
        s.source = name
        _core.check_scenario(s)
        return s


# ----------------------------------------------------------------- results


@dataclass(frozen=True)
class Step:
    """A step the robot took (``summary.json``'s ``steps``)."""

    foot: str  # "left" or "right"
    lift_time: float
    land_time: float  # < 0 while still in the air
    lift_pos: np.ndarray
    land_pos: np.ndarray
    length: float  # horizontal distance travelled (m)
    crossover: bool  # landed across the support foot
    lift_cop: tuple[np.ndarray, np.ndarray]  # planned CoP of each foot at the lift, sole frame
    lift_cop_measured: tuple[np.ndarray, np.ndarray]  # the same, from MuJoCo's contacts
    lift_contact: tuple[bool, bool]  # which feet touched the ground at the lift


@dataclass(frozen=True)
class Summary:
    """How a run ended (``summary.json``)."""

    fell: bool
    fall_time: float | None
    fall_reason: str | None
    recovered: bool  # at the end: on both feet, at rest and upright
    upright: bool  # at the end: trunk within 0.1 rad of its standing lean, CoM above 90 % of standing
    steps: tuple[Step, ...]
    foot_collisions: int  # the swing leg touching the other leg
    max_com_speed: float
    initial_com: np.ndarray
    final_com: np.ndarray
    solver_failures: int
    max_root_residual: float
    max_trunk_pitch: float  # rad, either way, over the run
    max_trunk_roll: float
    max_trunk_tilt: float  # the trunk's axis from vertical, whichever way
    min_com_height: float  # m
    mujoco_warnings: int
    timed_out: bool  # stopped at the scenario's max_wall_time
    unstable: bool  # MuJoCo reset the simulation after a bad number: a fall
    sim_time: float
    wall_time: float

    @staticmethod
    def _from_core(d: dict) -> "Summary":
        steps = tuple(
            Step(s["foot"], s["lift_time"], s["land_time"], np.asarray(s["lift_pos"]),
                 np.asarray(s["land_pos"]), s["length"], s["crossover"],
                 tuple(np.asarray(c) for c in s["lift_cop"]),
                 tuple(np.asarray(c) for c in s["lift_cop_measured"]),
                 tuple(s["lift_contact"]))
            for s in d["steps"])
        return Summary(
            fell=d["fell"],
            fall_time=d["fall_time"] if d["fell"] else None,
            fall_reason=d["fall_reason"] if d["fell"] else None,
            recovered=d["recovered"],
            upright=d["upright"],
            steps=steps,
            foot_collisions=d["foot_collisions"],
            max_com_speed=d["max_com_speed"],
            initial_com=np.asarray(d["initial_com"]),
            final_com=np.asarray(d["final_com"]),
            solver_failures=d["solver_failures"],
            max_root_residual=d["max_root_residual"],
            max_trunk_pitch=d["max_trunk_pitch"],
            max_trunk_roll=d["max_trunk_roll"],
            max_trunk_tilt=d["max_trunk_tilt"],
            min_com_height=d["min_com_height"],
            mujoco_warnings=d["mujoco_warnings"],
            timed_out=d["timed_out"],
            unstable=d["unstable"],
            sim_time=d["sim_time"],
            wall_time=d["wall_time"],
        )


_PHASES = np.array(["balance", "preparatory", "lifting", "landing"])
_SIDES = np.array(["left", "right"])


class Log(Mapping[str, np.ndarray]):
    """A run's log: one row per control tick, columns named as in ``log.csv``.

    ``log["com_x"]`` is a float array (NaN where the CSV has an empty field);
    ``log["phase"]`` and ``log["swing_foot"]`` are string arrays (``""`` for
    no swing foot). ``log.array`` is the whole (ticks, columns) float array,
    with the phase as 0-3 and the swing foot as 0 (left) or 1 (right).
    """

    def __init__(self, array: np.ndarray) -> None:
        self.array = array
        self.array.flags.writeable = False
        self.columns = tuple(_core.log_columns())
        self._index = {name: i for i, name in enumerate(self.columns)}

    def __getitem__(self, name: str) -> np.ndarray:
        if name not in self._index:
            raise KeyError(f"{name!r}: not a log column; the columns are log.columns")
        column = self.array[:, self._index[name]]
        if name == "phase":
            return _PHASES[column.astype(int)]
        if name == "swing_foot":
            out = np.full(column.shape, "", dtype="<U5")
            has = ~np.isnan(column)
            out[has] = _SIDES[column[has].astype(int)]
            return out
        return column

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __len__(self) -> int:
        return len(self.columns)

    @property
    def ticks(self) -> int:
        """The number of rows."""
        return self.array.shape[0]

    def __repr__(self) -> str:
        return f"Log({self.ticks} ticks x {len(self.columns)} columns)"


@dataclass(frozen=True)
class Result:
    """A run's summary and log."""

    summary: Summary
    log: Log


def _prepared(scenario: Scenario | PathLike, config: ControllerConfig | None,
              robot: PathLike | None, gains: Mapping[str, Any] | None,
              what: str) -> tuple[Any, ControllerConfig]:
    """The core scenario and the config a run of it takes: the scenario's robot
    and gains file replaced by ``robot`` and ``config``, ``gains`` over its own."""
    name = "scenario"
    if gains is not None and not isinstance(gains, Mapping):
        raise TypeError(f"{what}: gains: expected a mapping of dotted keys to values, got "
                        f"{gains!r}")
    if robot is not None:
        _core.check_file(_path(robot), f"{what}: robot")
    if not isinstance(scenario, Scenario):
        name = os.fspath(scenario)  # its errors name the file
        # A file replaced need not exist (a run folder from another machine).
        scenario = Scenario._load(scenario, check_files=robot is None and config is None)
    changes: dict[str, Any] = {}
    if robot is not None:
        changes["robot"] = robot
    if config is not None:
        changes["controller"] = config.path
    _gain_items(scenario.gains)  # a mapping, or the error says so
    merged = {**(config.overrides if config is not None else {}), **(scenario.gains or {})}
    for key, value in ({} if gains is None else gains).items():
        merged.pop(key, None)  # set last, as --set is
        merged[key] = value
    scenario = dataclasses.replace(scenario, gains=merged, **changes)
    core = scenario._to_core(name)
    return core, load_config(core.controller) if config is None else config


def run(scenario: Scenario | PathLike, *, config: ControllerConfig | None = None,
        robot: PathLike | None = None, gains: Mapping[str, Any] | None = None,
        out: PathLike | None = None) -> Result:
    """Runs a scenario (a :class:`Scenario` or a scenario YAML file).

    ``config`` replaces the scenario's controller config; the keys it replaced
    (:meth:`ControllerConfig.with_values`) are set over the robot's own gains,
    as the scenario's ``gains`` are. ``robot`` replaces the scenario's robot
    description, and ``gains`` are set over the scenario's own (as ``mstep run
    --robot``, ``--set``). With ``out``, the
    run folder is written as ``mstep run`` writes it (summary.json, log.csv,
    steps.csv, scenario.yaml, controller.yaml); otherwise nothing is written.
    """
    core, config = _prepared(scenario, config, robot, gains, "run")
    summary, log = _core.run(core, config._config, _path(out))
    return Result(Summary._from_core(summary), Log(log))


def render(scenario: Scenario | PathLike, out: PathLike, *,
           config: ControllerConfig | None = None, robot: PathLike | None = None,
           gains: Mapping[str, Any] | None = None, width: int = 960, height: int = 540,
           fps: int = 30, keyframes: int = 6) -> Result:
    """Runs a scenario and renders it, as ``mstep render`` does.

    ``out`` gets ``video.mp4`` (``width`` x ``height`` at ``fps``, with the
    controller's quantities drawn and a status overlay), ``keyframe_N.png``,
    ``strip.png`` (the key frames side by side) and the run folder of
    :func:`run`. Without a display an Xvfb is started for the rendering (and
    stopped at exit). ``config``, ``robot`` and ``gains`` as for :func:`run`.
    """
    core, config = _prepared(scenario, config, robot, gains, "render")
    sizes = []
    for key, value in (("width", width), ("height", height), ("fps", fps),
                       ("keyframes", keyframes)):
        try:
            if isinstance(value, bool):
                raise TypeError
            number = operator.index(value)  # int, NumPy integers
        except TypeError:
            raise TypeError(f"render: {key}: expected a whole number, got {value!r}") from None
        # Far out of range is out of range (the core's check gives the range).
        sizes.append(max(-1, min(number, 1 << 30)))
    summary, log = _core.render(core, config._config, os.fspath(out), *sizes)
    return Result(Summary._from_core(summary), Log(log))


def push(force: float, duration: float, heading_deg: float = 0.0, *, time: float = 1.0,
         sim_time: float = 5.0, stepping: bool = True, collision_avoidance: bool = True,
         priority: str | None = None, body: str = "", robot: PathLike | None = None,
         controller: PathLike | ControllerConfig | None = None,
         gains: Mapping[str, Any] | None = None, out: PathLike | None = None) -> Result:
    """Pushes the standing robot once, as ``mstep push`` does.

    ``heading_deg``: 0 forward, 90 the robot's left. ``controller`` is a config
    file or a :class:`ControllerConfig`. ``gains`` sets gains for this run by
    dotted key, over the robot's own, as ``mstep push --set``.
    """
    config = controller if isinstance(controller, ControllerConfig) else None
    scenario = Scenario(
        sim_time=sim_time,
        pushes=[Push(force, duration, heading_deg, time, body)],
        robot=robot,
        controller=config.path if config else controller,
        stepping=stepping,
        collision_avoidance=collision_avoidance,
        priority=priority,
        gains={} if gains is None else gains,
    )
    try:
        return run(scenario, config=config, out=out)
    except ValueError as e:  # named as push's arguments, not the scenario it builds
        text = str(e)
        for prefix in ("scenario: pushes[0].", "scenario: "):
            if text.startswith(prefix):
                raise ValueError("push: " + text[len(prefix):]) from None
        raise


# ------------------------------------------------------ the caller's loop


@dataclass(frozen=True)
class Telemetry:
    """What the last control tick decided (the log's quantities, unrounded)."""

    phase: str  # "balance", "preparatory", "lifting" or "landing"
    swing_foot: str  # the swing foot of the current or last step
    p_trigger: np.ndarray  # desired CoP indicators, eq. 9-10
    p_lift: np.ndarray
    p_target: np.ndarray
    has_step_target: bool  # s_des and s_proj hold values
    s_des: np.ndarray  # the target stepping point
    s_proj: np.ndarray  # the swing foot's target, Fig. 6
    r_Gd: np.ndarray  # desired CoM
    crossover: bool
    avoidance_active: bool
    ldot_d: np.ndarray  # desired momentum rate (eq. 1-2)
    kdot_d: np.ndarray
    hdot_a: np.ndarray  # admissible momentum rate [l̇; k̇] (stage 1)
    planned_force: tuple[np.ndarray, np.ndarray]  # each foot's planned GRF (left, right)
    planned_cop: tuple[np.ndarray, np.ndarray]  # each foot's planned CoP
    root_residual: float  # stage 3's free-joint residual (N)
    ok: bool  # False: a stage failed and the fallback command was sent
    com: np.ndarray
    l: np.ndarray  # linear momentum
    k: np.ndarray  # angular momentum about the CoM


class Controller:
    """mstep's controller on your own ``mujoco.MjModel`` and ``mujoco.MjData``.

    The model must be the robot description's MJCF (``load_robot().mjcf_path``),
    loaded by you, or, for a robot whose servos mstep turns into motors (a
    Menagerie robot, say), ``load_robot(path).make_model()``. Nothing is copied: the controller reads ``data`` and writes
    ``data.ctrl`` (and, for scheduled ``pushes``, adds their forces to
    ``data.xfrc_applied``); you keep your loop, viewer and recorder::

        controller.reset()
        for _ in range(round(5 / model.opt.timestep)):  # 5 s, in steps
            controller.step()
            mujoco.mj_step(model, data)

    Call :meth:`step` once before each ``mujoco.mj_step``. The run gives the
    same results, bit for bit, as ``mstep push`` / :func:`run` for the same
    pushes, from the standing pose that :meth:`reset` sets. ``gains`` sets
    gains by dotted key, over ``config`` and the robot's own
    (``{"stepping.leg_use": 1.0}``). With ``record_log``, :meth:`log` holds
    the last ``log_seconds`` of the run (``None``: all of it; a tick's row is
    84 numbers, 2.4 GB an hour at 1 ms).
    """

    _drive = True

    def __init__(self, model: _mujoco.MjModel, data: _mujoco.MjData,
                 robot: PathLike | None = None,
                 config: ControllerConfig | PathLike | None = None, *,
                 pushes: Sequence[Push] = (), stepping: bool = True,
                 collision_avoidance: bool = True, priority: str | None = None,
                 gains: Mapping[str, Any] | None = None, record_log: bool = True,
                 log_seconds: float | None = 60.0) -> None:
        if not isinstance(model, _mujoco.MjModel):
            raise TypeError(f"model: expected a mujoco.MjModel, got {type(model).__name__}")
        if not isinstance(data, _mujoco.MjData):
            raise TypeError(f"data: expected a mujoco.MjData, got {type(data).__name__}")
        if (data.qpos.shape[0], data.qvel.shape[0], data.ctrl.shape[0]) != (model.nq, model.nv,
                                                                             model.nu):
            raise ValueError("data: made for another model (its nq, nv or nu differ)")
        if log_seconds is not None:
            if isinstance(log_seconds, bool) or not isinstance(log_seconds, numbers.Real):
                raise TypeError(f"log_seconds: expected a number of seconds or None, got "
                                f"{log_seconds!r}")
            if not (math.isfinite(log_seconds) and 0 < log_seconds <= _core.max_sim_time):
                raise ValueError(f"log_seconds: expected a number > 0 and at most "
                                 f"{_core.max_sim_time:g} (or None: the whole run), got "
                                 f"{log_seconds!r}")
        if not isinstance(config, ControllerConfig):
            config = load_config(config)
        if gains is not None and not isinstance(gains, Mapping):
            raise TypeError(f"gains: expected a mapping of dotted keys to values, got {gains!r}")
        # Your loop runs as long as it steps; the pushes are checked against the
        # longest run a scenario may ask for.
        scenario = Scenario(sim_time=_core.max_sim_time, pushes=list(pushes), robot=robot,
                            controller=config.path, stepping=stepping,
                            collision_avoidance=collision_avoidance, priority=priority,
                            gains={**config.overrides, **({} if gains is None else gains)})
        self.model = model
        self.data = data
        self.config = config
        try:
            self._core = _core.LoopController(model, data, scenario._to_core(), config._config,
                                              record_log, float(log_seconds or 0.0),
                                              self._drive)
        except ValueError as e:
            default = _core.default_robot_path()
            if robot is None and str(e).startswith(default):
                raise ValueError(f"{e} (no robot given, so the model was taken for {default}'s; "
                                 "for another robot, robot=its description file)") from None
            raise

    def reset(self) -> None:
        """Puts ``data`` in the standing pose at time 0 and starts the controller anew."""
        self._core.reset()

    def step(self) -> None:
        """One control tick: reads ``data``, writes ``data.ctrl`` (call before ``mj_step``)."""
        self._core.step()

    @property
    def telemetry(self) -> Telemetry:
        """What the last tick decided."""
        t = self._core.telemetry()
        for key in ("planned_force", "planned_cop"):
            t[key] = tuple(np.asarray(v) for v in t[key])
        return Telemetry(**{k: (np.asarray(v) if hasattr(v, "shape") else v) for k, v in t.items()})

    @property
    def fallen(self) -> bool:
        """A body other than the feet touched the ground, or the pelvis sank below 60 %."""
        return self._core.fallen

    @property
    def run_over(self) -> bool:
        """Nothing more to judge: the simulation went unstable, or the robot fell 0.5 s ago
        (where ``mstep run`` stops)."""
        return self._core.run_over

    def summary(self) -> Summary:
        """The run so far, as :func:`run` reports it."""
        return Summary._from_core(self._core.summary())

    def log(self) -> Log:
        """The run's log so far (if ``record_log``): its last ``log_seconds``."""
        return Log(self._core.log())


class Referee(Controller):
    """mstep's harness without its controller: for a controller of your own.

    Your controller writes ``data.ctrl``; the referee applies the scheduled
    ``pushes`` (added to ``data.xfrc_applied``), watches for a fall and sums
    the run up as :func:`run` does, so your controller is judged as mstep's is
    (recovered: on both feet, at rest and upright at the end)::

        referee = mstep.Referee(model, data, pushes=[mstep.Push(60, 0.5, 0)])
        referee.reset()                 # the standing pose, at time 0
        for _ in range(round(8 / model.opt.timestep)):  # 8 s, in steps
            referee.step()              # before your controller, each mj_step
            data.ctrl[:] = my_controller(model, data)
            mujoco.mj_step(model, data)
        referee.summary().recovered

    ``robot`` is the robot description the model was made from (default:
    humanoid56); for a Menagerie robot use ``load_robot(path).make_model()``.
    The log's columns of what mstep's controller decides (indicators, targets,
    the plan) are NaN; the measured ones (CoM, momentum, contact forces,
    the feet, the push) are filled. :attr:`telemetry` has nothing to tell.
    """

    _drive = False

    def __init__(self, model: _mujoco.MjModel, data: _mujoco.MjData,
                 robot: PathLike | None = None, *, pushes: Sequence[Push] = (),
                 record_log: bool = True, log_seconds: float | None = 60.0) -> None:
        super().__init__(model, data, robot, pushes=pushes, stepping=False,
                         record_log=record_log, log_seconds=log_seconds)

    def step(self) -> None:
        """Applies the pushes and judges the last physics step (call before ``mj_step``)."""
        self._core.step()

    @property
    def telemetry(self) -> Telemetry:
        raise AttributeError("Referee: mstep's controller does not run, it has no telemetry")


# ----------------------------------------------------------------- sweeps


@dataclass(frozen=True, eq=False)  # its own __eq__: the fields hold arrays
class Envelope:
    """A push-recovery envelope: every push, and the limit per heading.

    ``runs[name]`` is an array with one value a push (the columns of
    ``runs.csv``: heading_deg, force, start_time, duration, stepping, fell,
    recovered, steps, crossovers, max_trunk_pitch, min_com_height, ..., but
    ``standing_com_height`` in place of ``com_drop``, which is
    1 - min_com_height / standing_com_height).
    ``stepping_limit[i]`` and ``postural_limit[i]`` are, for ``headings[i]``,
    the largest force recovered with every weaker one at every start time and
    duration (NaN: none, or that mode was not run). Two envelopes are equal
    when every push and limit is (NaN equal to NaN).
    """

    runs: dict[str, np.ndarray]
    headings: np.ndarray
    stepping_limit: np.ndarray
    postural_limit: np.ndarray
    summary_line: str

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Envelope):
            return NotImplemented
        same = lambda a, b: a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
        return (self.summary_line == other.summary_line and self.runs.keys() == other.runs.keys()
                and all(same(self.runs[k], other.runs[k]) for k in self.runs)
                and all(same(getattr(self, f), getattr(other, f))
                        for f in ("headings", "stepping_limit", "postural_limit")))

    __hash__ = None  # equal by value, and its arrays could change

    def summary(self) -> dict[str, float]:
        """The summary line's values: stepping_min_N, postural_median_N, ..."""
        items = (item.split("=") for item in self.summary_line.split()[1:])
        return {key: float(value) for key, value in items}


def _numbers(values: float | Sequence[float] | str, what: str) -> list[float]:
    if isinstance(values, str):
        return list(_core.parse_number_list(values, what))
    if isinstance(values, (int, float, np.integer, np.floating)) and not isinstance(values, bool):
        return [float(values)]
    try:
        return [float(v) for v in values]
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected a number, a list of numbers or 'FROM:TO:STEP', got "
                         f"{values!r}") from None


def _push_grid(name: str, headings: Any, forces: Any, start_times: Any,
               durations: Any) -> tuple[list[float], ...]:
    """A sweep's lists, checked as ``mstep sweep`` checks them, named as the arguments."""
    lists = {key: _numbers(values, f"{name}: {key}") for key, values in
             (("headings", headings), ("forces", forces), ("start_times", start_times),
              ("durations", durations))}
    for key, values in lists.items():
        if not values:
            raise ValueError(f"{name}: {key}: expected at least one number, got none")
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{name}: {key}: expected finite numbers, got {values}")
        first: dict[float, float] = {}  # value as compared (a heading mod 360): as given
        for v in values:
            seen = v % 360 if key == "headings" else v
            if seen in first:
                a, b = sorted((first[seen], v))
                same = f" (the same heading as {a:g})" if a != b else ""
                raise ValueError(f"{name}: {key}: {b:g} given twice{same}")
            first[seen] = v
    fs = lists["forces"]
    if fs != sorted(fs) or fs[0] < 0:
        raise ValueError(f"{name}: forces: expected ascending forces >= 0 (N), got {fs}")
    for key in ("start_times", "durations"):
        if min(lists[key]) < 0:
            raise ValueError(f"{name}: {key}: expected times >= 0 (s), got {lists[key]}")
    return tuple(lists.values())


def _modes(stepping: bool | Sequence[bool], name: str) -> list[bool]:
    """Stepping on, off, or both, each once."""
    modes = [stepping] if isinstance(stepping, (bool, np.bool_)) else stepping
    if isinstance(modes, (str, bytes)) or not all(isinstance(m, (bool, np.bool_)) for m in modes):
        raise TypeError(f"{name}: stepping: expected True, False or a list of them, got "
                        f"{stepping!r}")
    modes = [bool(m) for m in modes]
    if not modes or len(set(modes)) != len(modes):
        raise ValueError(f"{name}: stepping: expected True, False or both once each, got "
                         f"{stepping!r}")
    return modes


_BACKENDS = ("threads", "ray")


def _check_backend(backend: str, what: str) -> None:
    if backend not in _BACKENDS:
        raise ValueError(f"{what}: backend: expected 'threads' or 'ray', got {backend!r}")


def _ray(what: str) -> Any:
    """Ray, connected: the cluster of ``ray.init()`` (``RAY_ADDRESS``, or a local one)."""
    try:
        import ray
    except ImportError as e:
        raise ImportError(
            f"{what}: backend 'ray' needs Ray: pip install 'mstep[cluster]' (or ray)") from e
    if not ray.is_initialized():
        # Ray waits for a cluster that does not answer, retrying for minutes:
        # an address where nothing listens is refused at once instead.
        address = os.environ.get("RAY_ADDRESS", "")
        target = address.removeprefix("ray://")
        if target not in ("", "auto", "local"):
            host, _, port = target.rpartition(":")
            try:
                socket.create_connection((host, int(port)), timeout=10).close()
            except (OSError, ValueError) as e:
                raise ConnectionError(
                    f"{what}: RAY_ADDRESS={address}: expected a Ray cluster there, and none "
                    f"answers ({e})") from e
        ray.init()
    return ray


def _node_path(p: PathLike | None) -> str:
    """A file as the cluster's nodes find it: absolute, so not on a worker's own cwd."""
    return os.path.abspath(_path(p)) if p else ""


def _sweep_part(args: tuple, first: int, count: int) -> tuple[str, str, list[list[float]]]:
    """Pushes [first, first + count) of a sweep, where a Ray worker runs them."""
    runs = _core.sweep_part(_core.sweep_spec(*args), first, count)
    return __version__, _core.mujoco_version(), runs


def _ray_sweep_rows(args: tuple, chunk: int | None, what: str,
                    progress: Any = None) -> list[list[float]]:
    """A sweep's runs (as numbers, in its order) from Ray tasks of ``chunk`` pushes.

    ``progress(done, total)``, if given, is called as tasks finish.
    """
    spec = _core.sweep_spec(*args)
    _core.sweep_part(spec, 0, 0)  # bad input fails here, once, before any task
    if chunk is not None and int(chunk) < 1:
        raise ValueError(f"{what}: chunk: expected a number of pushes >= 1, got {chunk!r}")
    ray = _ray(what)
    n = _core.sweep_push_count(spec)
    cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
    size = int(chunk) if chunk is not None else max(1, -(-n // (4 * cpus)))
    task = ray.remote(num_cpus=args[-1])(_sweep_part)
    counts = {first: min(size, n - first) for first in range(0, n, size)}
    refs = [task.remote(args, first, count) for first, count in counts.items()]
    if progress is not None:
        pushes = dict(zip(refs, counts.values()))
        pending, done = list(refs), 0
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            done += sum(pushes[ref] for ref in finished)
            progress(done, n)
    rows: list[list[float]] = []
    for version, mujoco, part in ray.get(refs):
        _same_build(version, mujoco, what)
        rows.extend(part)
    return rows


def _ray_runner(spec: Any, progress: Any = None) -> list[list[float]]:
    """A sweep the C++ core poses (``mstep sweep --ray``, tune's), on Ray: one thread a task."""
    (headings, forces, start_times, durations, stepping, robot, controller, gains, sim_time,
     _) = _core.sweep_spec_args(spec)
    args = (headings, forces, start_times, durations, stepping, _node_path(robot),
            _node_path(controller), gains, sim_time, 1)
    return _ray_sweep_rows(args, None, "sweep", progress)


def _same_build(version: str, mujoco: str, what: str) -> None:
    if (version, mujoco) != (__version__, _core.mujoco_version()):
        raise RuntimeError(
            f"{what}: a Ray worker runs mstep {version} on MuJoCo {mujoco}, this process mstep "
            f"{__version__} on MuJoCo {_core.mujoco_version()}; install the same on every node, "
            "or the pushes would not be those of one sweep")


def sweep(headings: float | Sequence[float] | str = 0.0,
          forces: Sequence[float] | str = "40:200:10", *,
          start_times: float | Sequence[float] | str = 1.0,
          durations: float | Sequence[float] | str = 0.5,
          stepping: bool | Sequence[bool] = (True, False), sim_time: float = 8.0,
          robot: PathLike | None = None, controller: PathLike | None = None,
          gains: Mapping[str, Any] | None = None, workers: int | None = None,
          out: PathLike | None = None, backend: str = "threads",
          chunk: int | None = None) -> Envelope:
    """Pushes at every heading x force x start time x duration, as ``mstep sweep``.

    Lists are sequences or ``"FROM:TO:STEP"`` / ``"A,B,C"`` strings, e.g.
    ``sweep("0:345:15", "60:150:10", start_times=(1.0, 1.17))``. ``stepping``
    is True, False or both (the default). The pushes run on ``workers``
    threads (default: the cores); the results do not depend on how many.
    Each push is simulated for ``sim_time`` seconds, as ``mstep sweep``.
    ``gains`` sets gains for every push by dotted key, as ``--set``.
    With ``out``, runs.csv, envelope.csv, limits.md (the limits per heading,
    with Δv, stepping over postural balance and the pushes recovered) and
    envelope.png are written there.

    ``backend="ray"`` runs the pushes as Ray tasks of ``chunk`` pushes each
    (default: four tasks for each CPU of the cluster), on the cluster
    ``ray.init()`` joins (``RAY_ADDRESS``; without it, one it starts on this
    machine) unless Ray is already initialised; each task runs on ``workers``
    threads (default 1). Every node needs this mstep, on the same MuJoCo, and
    the robot's and gains' files at the same paths; the result is the same,
    bit for bit, as on threads here.
    """
    _check_backend(backend, "sweep")
    modes = _modes(stepping, "sweep")
    hs, fs, ts, ds = _push_grid("sweep", headings, forces, start_times, durations)
    on_ray = backend == "ray"
    threads = int(workers if workers is not None else (1 if on_ray else os.cpu_count() or 1))
    args = (hs, fs, ts, ds, modes, _node_path(robot) if on_ray else _path(robot),
            _node_path(controller) if on_ray else _path(controller), _gain_items(gains),
            float(sim_time), threads)
    spec = _core.sweep_spec(*args)
    if not on_ray:
        columns, runs, limits, line = _core.sweep(spec, _path(out))
    else:
        rows = _ray_sweep_rows(args, chunk, "sweep")
        columns, runs, limits, line = _core.sweep_finish(spec, rows, _path(out))
    runs.flags.writeable = False
    table = {name: runs[:, i] for i, name in enumerate(columns)}
    return Envelope(table, limits[:, 0].copy(), limits[:, 1].copy(), limits[:, 2].copy(), line)


@dataclasses.dataclass(frozen=True)
class Tuning:
    """What :func:`tune` chose, and how the tuning and held-out pushes went.

    ``gains`` maps the chosen dotted keys to their YAML values (apply them
    with ``gains=`` or put ``gains_yaml`` in the robot's description);
    ``trials`` lists each set of candidates scored, with the tuning pushes it
    recovered; ``skipped`` names the candidates the robot's own gains already
    set, and ``not_for_robot`` those that do not apply to it, as "NAME: why"
    (``sole_friction`` on soles no less slippery than the plan assumes);
    ``tuning`` and ``held_out`` are (recovered before, recovered after,
    pushes); ``holds_out`` says whether the choice adds at least
    ``min_gain`` of the held-out pushes too (a choice that does not fits the
    tuning pushes, not the robot); ``report`` is the Markdown report
    ``mstep tune`` writes.
    """

    chosen: list[str]
    skipped: list[str]
    not_for_robot: list[str]
    gains: dict[str, str]
    trials: list[tuple[list[str], int]]
    tuning: tuple[int, int, int]
    held_out: tuple[int, int, int]
    holds_out: bool
    report: str
    gains_yaml: str


def gain_candidates() -> dict[str, tuple[str, dict[str, str]]]:
    """The switches :func:`tune` tries: name -> (the symptom it mends, its gains).

    A value ``"soles"`` (``sole_friction``'s) stands for the robot's own: the
    friction MuJoCo gives its soles on the floor (:attr:`Robot.sole_friction`).
    """
    return {name: (symptom, dict(gains)) for name, symptom, gains in _core.gain_candidates()}


def tune(robot: PathLike, *, candidates: Sequence[str] | None = None,
         speeds: Sequence[float] | str | None = None,
         start_times: Sequence[float] | str | None = None, min_gain: float = 0.02,
         controller: PathLike | None = None, workers: int | None = None,
         out: PathLike | None = None, backend: str = "threads") -> Tuning:
    """A robot's own gains, as ``mstep tune``: chosen on tuning pushes, judged on held-out ones.

    From the robot's own gains, each round adds the candidate (of
    :func:`gain_candidates`, or those named) that recovers the most tuning
    pushes, while it adds at least ``min_gain`` of them. The tuning pushes are
    0.5 s at 8 headings from each of ``start_times`` (default 1.0 s, 1.17 s),
    of Δv = F·T/m in ``speeds`` (m/s, default 0.2 to 2.0 by 0.2); the held-out
    ones lie between them (headings 22.5° + k·45°, from 1.08 s and 1.22 s,
    speeds halfway between and beyond; of one speed, 1.25 times it). With ``out``, the report, the gains,
    the trials and every run are written there. ``backend="ray"`` runs each
    sweep's pushes as Ray tasks, as :func:`sweep` does (one thread a task): the
    same choice, bit for bit.
    """
    _check_backend(backend, "tune")
    if backend == "ray":
        _ray("tune")  # connected before the first sweep, or refused at once
    result = _core.tune(
        _path(robot), _path(controller), list(candidates or []),
        _numbers(speeds, "tune: speeds") if speeds is not None else [],
        _numbers(start_times, "tune: start_times") if start_times is not None else [],
        float(min_gain), int(workers if workers is not None else (os.cpu_count() or 1)),
        _path(out), _ray_runner if backend == "ray" else None)
    return Tuning(chosen=list(result["chosen"]), skipped=list(result["skipped"]),
                  not_for_robot=list(result["not_for_robot"]), gains=dict(result["gains"]),
                  trials=[(list(names), int(n)) for names, n in result["trials"]],
                  tuning=tuple(result["tuning"]), held_out=tuple(result["held_out"]),
                  holds_out=bool(result["holds_out"]), report=result["report"],
                  gains_yaml=result["gains_yaml"])


def _controller_push(make_controller: Any, robot: str, heading: float, force: float,
                     start_time: float, duration: float, sim_time: float) -> bool:
    """One push of :func:`sweep_controller`: recovered or not."""
    description = load_robot(robot or None)
    model = description.make_model()
    data = _mujoco.MjData(model)
    referee = Referee(model, data, robot or None,
                      pushes=[Push(force, duration, heading, start_time)], record_log=False)
    referee.reset()
    try:
        step = make_controller(model, data, description)
        if not callable(step):
            raise TypeError(f"sweep_controller: make_controller: expected it to return a "
                            f"function of no arguments, got {step!r}")
        while data.time < sim_time - 1e-9:
            referee.step()
            if referee.run_over:
                break
            step()
            _mujoco.mj_step(model, data)
    except Exception as e:  # the caller's code failed: say in which push
        if hasattr(e, "add_note"):
            e.add_note(f"sweep_controller: in the push at {heading:g}°, {force:g} N for "
                       f"{duration:g} s from {start_time:g} s")
        raise
    return referee.summary().recovered


def _controller_push_on_node(*args: Any) -> tuple[str, str, bool]:
    """:func:`_controller_push` where a Ray worker runs it, with the build it ran on."""
    return __version__, _core.mujoco_version(), _controller_push(*args)


def sweep_controller(make_controller: Any, headings: float | Sequence[float] | str = 0.0,
                     forces: Sequence[float] | str = "40:200:10", *,
                     start_times: float | Sequence[float] | str = 1.0,
                     durations: float | Sequence[float] | str = 0.5, sim_time: float = 8.0,
                     robot: PathLike | None = None,
                     workers: int | None = None, backend: str = "threads") -> Envelope:
    """A push-recovery envelope of a controller of your own, judged as :func:`sweep` judges.

    ``make_controller(model, data, robot)`` is called once a push, after the
    standing pose is set, and returns a function of no arguments that writes
    ``data.ctrl`` (called before each ``mj_step``); ``robot`` is the
    :class:`Robot`. It must be a module-level function (the pushes run in a
    pool of ``workers`` processes, default the cores; the results do not depend
    on how many); with ``backend="ray"``, as Ray tasks, one a push, on the cluster
    :func:`sweep` uses (``make_controller`` then need not be module-level, as Ray
    pickles it by value; the robot's files must be at the same paths on every
    node). The envelope's ``stepping_limit`` holds the controller's
    limits, ``postural_limit`` is NaN; ``runs`` has heading_deg, force,
    start_time, duration and recovered. An exception in ``make_controller`` or
    the function it returns is raised as it is, with a note naming the push.
    """
    import concurrent.futures
    import multiprocessing

    if getattr(multiprocessing.current_process(), "_inheriting", False):
        # A pool process importing a script that calls this at its top level:
        # it ends here, quietly, and the caller's pool says why (below).
        raise SystemExit(1)
    if not callable(make_controller):
        raise TypeError(f"make_controller: expected a function, got {make_controller!r}")
    hs, fs, ts, ds = _push_grid("sweep_controller", headings, forces, start_times, durations)
    _check_backend(backend, "sweep_controller")
    if not (math.isfinite(sim_time) and sim_time > 0):
        raise ValueError(f"sweep_controller: sim_time: expected a number > 0, got {sim_time!r}")
    if sim_time > _core.max_sim_time:
        raise ValueError(f"sweep_controller: sim_time: expected at most "
                         f"{_core.max_sim_time:g} s, got {sim_time:g}")
    if max(ts) >= sim_time:
        raise ValueError(f"sweep_controller: start_times: expected start times before sim_time "
                         f"({sim_time:g} s): a later push would never happen")
    path = _node_path(robot) if backend == "ray" else _path(robot)
    load_robot(path or None)  # a bad description fails here, once
    pushes = [(h, f, t, d) for h in hs for f in fs for t in ts for d in ds]
    n = int(workers if workers is not None else (os.cpu_count() or 1))
    if backend == "ray":
        ray = _ray("sweep_controller")
        task = ray.remote(num_cpus=1)(_controller_push_on_node)
        recovered = []
        for version, mujoco, r in ray.get(
                [task.remote(make_controller, path, *p, sim_time) for p in pushes]):
            _same_build(version, mujoco, "sweep_controller")
            recovered.append(r)
    elif n <= 1:
        recovered = [_controller_push(make_controller, path, *p, sim_time) for p in pushes]
    else:
        import pickle

        try:
            pickle.dumps(make_controller)
        except (pickle.PicklingError, AttributeError, TypeError):
            raise TypeError(
                f"sweep_controller: make_controller: the pool's processes cannot be given "
                f"{getattr(make_controller, '__qualname__', make_controller)!r} (a lambda or a "
                f"function defined inside another): define it at a module's top level, or pass "
                f"workers=1") from None
        try:
            with concurrent.futures.ProcessPoolExecutor(
                    n, mp_context=multiprocessing.get_context("spawn")) as pool:
                futures = [pool.submit(_controller_push, make_controller, path, *p, sim_time)
                           for p in pushes]
                recovered = [f.result() for f in futures]
        except concurrent.futures.process.BrokenProcessPool:
            raise RuntimeError(
                "sweep_controller: a process of the pool ended before its pushes were done; the "
                "pool's processes import the calling script, so a script that calls "
                "sweep_controller at its top level needs the call under "
                "`if __name__ == \"__main__\":` (or workers=1)") from None
    limits = np.array(_core.envelope_limits(hs, fs, ts, ds, [
        (*p, r) for p, r in zip(pushes, recovered)]), dtype=float)
    limits[limits < 0] = np.nan
    table = {name: np.array([p[i] for p in pushes], dtype=float)
             for i, name in enumerate(("heading_deg", "force", "start_time", "duration"))}
    table["recovered"] = np.array(recovered, dtype=float)
    for column in table.values():
        column.flags.writeable = False
    # As the command line's line: a heading with nothing recovered counts as 0 N.
    line = (f"envelope: stepping_min_N={np.min(np.nan_to_num(limits, nan=0.0)):g} "
            f"stepping_recovered={int(sum(recovered))} stepping_runs={len(pushes)}")
    return Envelope(table, np.array(hs), limits, np.full(len(hs), np.nan), line)
