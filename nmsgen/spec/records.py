"""The records of a validated spec: frozen dataclasses, constructed by keyword only.

Units: SI (m, kg, s, N); angles in rad; normalised fascicle lengths are marked "in L0".
Frames, signs and units: :mod:`nmsgen.conventions`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from ..muscle.registry import DEFAULT_MODEL


@dataclass(frozen=True, kw_only=True)
class Position:
    """A point fixed in a segment's body frame (m).

    ``kind`` is ``"distal"`` (the segment's far end, ``[length, 0, 0]``, following the length
    parameter), ``"axial"`` (``[x, 0, 0]``), ``"xy"`` (``[x, y, 0]``) or ``"xyz"``.
    """

    kind: Literal["distal", "axial", "xy", "xyz"]
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


@dataclass(frozen=True, kw_only=True)
class Segment:
    """A rigid segment. ``com`` and ``inertia`` are ``None`` when the defaults apply."""

    name: str
    length: float
    mass: float | None
    width: float | None
    com: Position | None
    inertia: float | tuple[float, ...] | None   # Izz, or (Ixx, Iyy, Izz), or (Ixx, Iyy, Izz, Ixy, Iyz, Ixz)
    fixed: bool
    origin: tuple[float, float]
    angle: float
    source: str

    @property
    def massless(self) -> bool:
        """A moving segment of mass 0 and no inertia (an intermediate frame, as between the two
        pin joints of a universal joint): it adds no body to the dynamics."""
        return not self.fixed and self.mass == 0.0


@dataclass(frozen=True, kw_only=True)
class Coordinate:
    """One generalized coordinate of a joint.

    ``kind`` ``"rotation"``: an angle (rad); for the rotational joint types (revolute, universal,
    spherical) a rotation about ``axis`` (``x``, ``y`` or ``z``) of the frame reached by the
    joint's previous rotations (a body-fixed sequence). ``"translation"``: a distance (m). For
    sliders, planar and custom joints ``axis`` is ``""``: the joint's ``transforms`` say what
    the coordinate drives. ``initial_angle`` is the initial value in SI units (rad for a rotation,
    m for a translation; the property ``initial_value`` is the same number), ``range`` is
    ``(minimum, maximum)`` in the same unit or ``None``. A ``locked`` coordinate is held at its
    initial value (not a degree of freedom). ``clamped`` is OpenSim's: the value must start inside
    the range (``simulate`` refuses an initial state outside it, never clamping it); as in
    OpenSim's forward dynamics nothing holds it there during a run (a joint's ``limit_stiffness``
    gives a limit force, clamped or not).
    """

    name: str
    axis: str
    initial_angle: float
    range: tuple[float, float] | None
    kind: Literal["rotation", "translation"] = "rotation"
    locked: bool = False
    clamped: bool = False

    @property
    def initial_value(self) -> float:
        """The initial value (rad or m)."""
        return self.initial_angle


@dataclass(frozen=True, kw_only=True)
class Transform:
    """One axis of a joint's spatial transform (OpenSim's ``TransformAxis``): a rotation by (or a
    translation along) the unit vector ``axis`` of the amount ``function(q)`` (rad or m) of the
    coordinate ``coordinate`` (``None``: a constant ``function``). Translation axes are in the
    joint's frame in the parent; rotation axes in the frame the previous rotations reached.
    ``function`` is a :data:`nmsgen.spec.functions.Function` (typed ``Any`` here: the functions'
    validation imports the spec's checks, which import these records)."""

    kind: Literal["rotation", "translation"]
    axis: tuple[float, float, float]
    coordinate: str | None
    function: Any


@dataclass(frozen=True, kw_only=True)
class Coupler:
    """A coupled coordinate (OpenSim's ``CoordinateCouplerConstraint``): ``dependent`` =
    ``function(independent)`` (a :data:`nmsgen.spec.functions.Function`), eliminated from the
    degrees of freedom."""

    name: str
    dependent: str
    independent: str
    function: Any
    source: str


@dataclass(frozen=True, kw_only=True)
class JointLimit:
    """A passive joint-limit torque, off inside the range of motion and stiff beyond it:
    ``stiffness`` (N m/rad), ``damping`` (N m s/rad), ``transition`` (rad) of the smooth onset."""

    stiffness: float
    damping: float
    transition: float


@dataclass(frozen=True, kw_only=True)
class Joint:
    """A joint: its ``coordinates`` and, for sliders, planar and custom joints (``kind``), the
    ``transforms`` they drive; the rotational kinds (revolute, universal, spherical) rotate about
    their coordinates' axes in sequence and have no ``transforms``.

    The joint's frame in the parent is the parent's frame moved to ``location`` and rotated by
    ``orientation`` (rad, body-fixed X-Y-Z); the joint's frame in the child is at
    ``child_location`` (``None``: the child's origin), rotated by ``child_orientation``. The
    joint's motion takes the first to the second (OpenSim's joint frames).
    """

    name: str
    parent: str
    child: str
    location: Position
    coordinates: tuple[Coordinate, ...]
    limit: JointLimit | None
    source: str
    kind: str = "revolute"
    transforms: tuple[Transform, ...] = ()
    orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    child_location: Position | None = None
    child_orientation: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def in_plane(self) -> bool:
        """True when the joint keeps its child in the x–y plane: it rotates only about z and
        translates only in x–y, and its frames are not offset or turned out of the plane."""
        if self.transforms:
            moves_in_plane = all(t.axis[:2] == (0.0, 0.0) if t.kind == "rotation" else t.axis[2] == 0.0
                                 for t in self.transforms)
        else:
            moves_in_plane = self.axes == ("z",)
        flat = self.child_location is None or self.child_location.kind != "xyz" or self.child_location.z == 0.0
        return (moves_in_plane and flat and self.orientation[:2] == (0.0, 0.0)
                and self.child_orientation[:2] == (0.0, 0.0))

    @property
    def simple_hinge(self) -> bool:
        """A z-axis hinge with no frame offsets beyond ``location`` and no locked coordinate: the
        joint the planar derivation handles."""
        return (self.kind in ("revolute", "hinge") and self.axes == ("z",) and not self.coordinates[0].locked
                and self.orientation == (0.0, 0.0, 0.0) and self.child_location is None
                and self.child_orientation == (0.0, 0.0, 0.0))

    @property
    def axes(self) -> tuple[str, ...]:
        return tuple(c.axis for c in self.coordinates)

    @property
    def initial_angle(self) -> float:
        """The initial angle of a single-axis joint (rad)."""
        return self.coordinates[0].initial_angle

    @property
    def range(self) -> tuple[float, float] | None:
        """The range of motion of a single-axis joint (rad)."""
        return self.coordinates[0].range


@dataclass(frozen=True, kw_only=True)
class PointMass:
    """A particle fixed to a segment (kg, position in the segment's frame)."""

    name: str
    segment: str
    mass: float
    position: Position
    source: str


@dataclass(frozen=True, kw_only=True)
class NamedPoint:
    """A point whose position, velocity and Jacobian are model outputs."""

    name: str
    segment: str
    position: Position
    source: str


@dataclass(frozen=True, kw_only=True)
class PointForce:
    """An external force applied at a named point, an input in world components (N)."""

    name: str
    point: str
    source: str


@dataclass(frozen=True, kw_only=True)
class Activation:
    """How a fiber population is activated (see :mod:`nmsgen.muscle.activation`)."""

    kind: Literal["constant", "input", "first_order", "virtual_muscle", "de_groote_2016"]
    level: float = 0.0          # constant: the activation; input/first_order/de_groote_2016: initial value
    rise_time: float = 0.030    # first_order (s)
    fall_time: float = 0.150    # first_order (s)


@dataclass(frozen=True, kw_only=True)
class FiberPopulation:
    """A fiber population of a muscle: its parameter set, its fraction of the PCSA, its
    activation and the parameter overrides that apply to it (sorted by name)."""

    name: str
    parameter_set: str
    fraction: float
    activation: Activation
    overrides: tuple[tuple[str, float], ...]


@dataclass(frozen=True, kw_only=True)
class ViaPoint:
    """A point of a muscle path, fixed in ``segment``'s frame (m)."""

    segment: str
    x: float
    y: float
    z: float = 0.0


@dataclass(frozen=True, kw_only=True)
class HillParameters:
    """The parameters of a Hill-type (De Groote et al. 2016) muscle beyond F0, the optimal fiber
    length and the tendon slack length (kept in :class:`Muscle`'s ``max_isometric_force``,
    ``optimal_fascicle_length`` and ``tendon_length``). ``substituted_from`` names the OpenSim
    muscle class whose curves De Groote's replace ("" when none)."""

    pennation_angle_at_optimal: float = 0.0           # rad
    max_contraction_velocity: float = 10.0            # optimal fiber lengths per s
    tendon_strain_at_one_norm_force: float = 0.049
    passive_fiber_strain_at_one_norm_force: float = 0.6
    fiber_damping: float = 0.0                        # F0 per normalised fiber velocity
    activation_time_constant: float = 0.015           # s
    deactivation_time_constant: float = 0.060         # s
    curves: str = "de_groote_2016"
    substituted_from: str = ""


@dataclass(frozen=True, kw_only=True)
class ConditionalPathPoint:
    """A path point fixed in ``segment``'s frame (m) that is part of the path only while the
    coordinate ``coordinate`` lies inside ``range`` (rad or m, ``(lo, hi)``), as OpenSim's
    ConditionalPathPoint; nmsgen switches it on and off smoothly (:mod:`nmsgen.muscle.pathways`)."""

    segment: str
    x: float
    y: float
    z: float = 0.0
    coordinate: str
    range: tuple[float, float]


@dataclass(frozen=True, kw_only=True)
class MovingPathPoint:
    """A path point in ``segment``'s frame whose x, y and z (m) are functions of one coordinate
    ``coordinate`` (rad or m), as OpenSim's MovingPathPoint. Each is a
    :data:`nmsgen.spec.functions.Function` (typed ``Any`` here, as :class:`Transform`'s)."""

    segment: str
    x: Any
    y: Any
    z: Any
    coordinate: str


#: A point of a muscle path.
PathPoint = ViaPoint | ConditionalPathPoint | MovingPathPoint


@dataclass(frozen=True, kw_only=True)
class WrapCylinder:
    """A cylinder the path wraps over, as OpenSim's WrapCylinder: ``radius`` and ``length`` (m),
    its centre ``location`` (m) and ``orientation`` (rad, body-fixed X-Y-Z) in ``segment``'s
    frame; its axis is its own z. ``quadrant`` (``"+x"``, ``"-x"``, ``"+y"``, ``"-y"`` of the
    cylinder's frame, or ``"all"``) is the side the path must pass; ``between = (i, j)`` the
    path points (0-based, i < j) whose segments it may wrap."""

    segment: str
    radius: float
    length: float
    location: tuple[float, float, float]
    orientation: tuple[float, float, float]
    quadrant: Literal["+x", "-x", "+y", "-y", "all"]
    between: tuple[int, int]
    source: str = ""


@dataclass(frozen=True, kw_only=True)
class Muscle:
    """One musculotendon unit.

    Geometry is exactly one of: ``moment_arms`` (constant, m, per joint), ``polynomials``
    (r(q) = Σ c_k q^k per joint, q in rad), ``path`` (via points; r = −∂L/∂q derived) or
    ``prescribed`` (an ergometer: the path velocity is an input). Moment-arm sign: r > 0 when the
    muscle shortens as the joint angle grows, so its tension drives the angle up.
    """

    name: str
    origin: str | None
    insertion: str | None
    max_isometric_force: float       # F0 (N)
    optimal_fascicle_length: float   # L0 (m)
    max_fascicle_length: float       # Lmax (m), for the passive stretch element
    force_length: Literal["on", "off", "frozen"]
    force_velocity: bool
    passive: bool
    passive_viscosity: bool
    tendon: Literal["none", "rigid", "compliant"]
    tendon_length: float             # L0T (m): tendon length at which it carries F0
    junction_mass: float             # kg, compliant tendon only
    initial_fascicle_length: float | None   # in L0, at the spec's initial posture
    path_length: float | None        # m, at the spec's initial posture
    moment_arms: tuple[tuple[str, float], ...]
    polynomials: tuple[tuple[str, tuple[float, ...]], ...]
    path: tuple[PathPoint, ...]
    prescribed: bool
    fibers: tuple[FiberPopulation, ...]
    source: str
    model: str = DEFAULT_MODEL       # the muscle model (nmsgen.muscle.registry)
    #: A Hill-type muscle's parameters (``model = "de_groote_2016"``); ``None`` for Brown–Scott–Loeb.
    #: Such a muscle keeps its optimal fiber length in ``optimal_fascicle_length``, its tendon slack
    #: length in ``tendon_length``, its activation in ``fibers[0]``; the other Brown–Scott–Loeb
    #: fields hold neutral values (``max_fascicle_length``: where the passive force reaches F0).
    hill: HillParameters | None = None
    wraps: tuple[WrapCylinder, ...] = ()   # wrapping surfaces of a path

    @property
    def geometry(self) -> str:
        if self.prescribed:
            return "prescribed"
        if self.path:
            return "path"
        return "polynomial" if self.polynomials else "constant"


@dataclass(frozen=True, kw_only=True)
class Spec:
    """A validated model description. Joints are in topological order (parents first)."""

    file: str
    name: str
    description: str
    gravity: float
    segments: tuple[Segment, ...]
    joints: tuple[Joint, ...]
    point_masses: tuple[PointMass, ...]
    points: tuple[NamedPoint, ...]
    forces: tuple[PointForce, ...]
    muscles: tuple[Muscle, ...] = ()
    couplers: tuple[Coupler, ...] = ()
    #: Reflex pathways (:class:`nmsgen.spec.reflexes.Reflex`), empty for a reflex-free model.
    reflexes: tuple = ()
    #: SHA-256 (hex) of the TOML text the spec was parsed from (UTF-8), set by
    #: :func:`nmsgen.spec.parse_spec`.
    source_sha256: str = ""

    @property
    def coordinates(self) -> tuple[Coordinate, ...]:
        """The degrees of freedom: every joint's coordinates, joints in topological order, except
        the locked ones and the dependent coordinates of couplers."""
        dependent = {c.dependent for c in self.couplers}
        return tuple(c for c in self.all_coordinates if not c.locked and c.name not in dependent)

    @property
    def all_coordinates(self) -> tuple[Coordinate, ...]:
        """Every joint's coordinates, locked and coupled ones included."""
        return tuple(c for j in self.joints for c in j.coordinates)

    @property
    def spatial(self) -> bool:
        """True when the model leaves the x–y plane: a joint that rotates about an axis other than z
        or translates out of the plane (:attr:`nmsgen.spec.records.Joint.in_plane`), a point off
        the plane, or a full inertia tensor."""
        def off_plane(position: Position | None) -> bool:
            return position is not None and position.kind == "xyz" and position.z != 0.0

        return (any(not j.in_plane or off_plane(j.location) for j in self.joints)
                or any(isinstance(s.inertia, tuple) or off_plane(s.com) for s in self.segments)
                or any(off_plane(p.position) for p in self.point_masses + self.points)
                or any(path_leaves_plane(m) for m in self.muscles))

    @property
    def base(self) -> Segment:
        return next(s for s in self.segments if s.fixed)

    def segment(self, name: str) -> Segment:
        return next(s for s in self.segments if s.name == name)

    def point(self, name: str) -> NamedPoint:
        return next(p for p in self.points if p.name == name)

    def joint_of(self, segment: str) -> Joint | None:
        """The joint whose child is ``segment`` (``None`` for the base)."""
        return next((j for j in self.joints if j.child == segment), None)


def path_leaves_plane(muscle: Muscle) -> bool:
    """True when a muscle's path points or wrapping cylinders leave the x–y plane (a point with
    z ≠ 0, a moving point whose z is not the constant 0, a cylinder off the plane or whose axis
    is not the z axis)."""
    for point in muscle.path:
        if isinstance(point, MovingPathPoint):
            if getattr(point.z, "value", None) != 0.0:     # only a ConstantFunction has a value
                return True
        elif point.z:
            return True
    return any(w.location[2] or w.orientation[0] or w.orientation[1] for w in muscle.wraps)
