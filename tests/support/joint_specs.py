"""Specs of models with translational and coordinate-function joints (issue 10), shared by the
cross-checks and the symbolic tests. Every segment gives its inertia [Ixx, Iyy, Izz] about its
centre of mass and its ``com``, so that the MuJoCo models (tests/support/mujoco_models.py) can be
written from the same numbers."""
from __future__ import annotations

HEAD = '[model]\nname = "{name}"\n\n[[segments]]\nname = "ground"\nlength = 0.2\nfixed = true\n'


def segment(name: str, mass: float, com: tuple, inertia: tuple, length: float = 0.4) -> str:
    return (f'\n[[segments]]\nname = "{name}"\nlength = {length}\nmass = {mass}\ncom = {list(com)}\n'
            f"inertia = {list(inertia)}\n")


def joint(name: str, parent: str, child: str, location: tuple, **keys) -> str:
    text = f'\n[[joints]]\nname = "{name}"\nparent = "{parent}"\nchild = "{child}"\nlocation = {list(location)}\n'
    for key, value in keys.items():
        text += f"{key} = {_toml(value)}\n"
    return text


def _toml(value) -> str:
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(float(value)) if isinstance(value, float) else repr(value)


CART = dict(mass=2.0, com=(0.0, 0.0, 0.0), inertia=(0.01, 0.02, 0.025))
POLE = dict(mass=0.5, com=(0.3, 0.0, 0.0), inertia=(0.0004, 0.015, 0.0152))
PELVIS = dict(mass=8.0, com=(0.02, 0.05, 0.0), inertia=(0.06, 0.05, 0.08))
THIGH = dict(mass=3.0, com=(0.0, -0.18, 0.0), inertia=(0.04, 0.006, 0.041))
SHANK = dict(mass=1.5, com=(0.0, -0.2, 0.0), inertia=(0.02, 0.002, 0.021))
HIP = (0.0, -0.1, 0.0)
KNEE = (0.0, -0.4, 0.0)
DIAGONAL = (0.6, 0.8, 0.0)


def cart_pole() -> str:
    """A cart on a horizontal slider with a pendulum hinged at its centre."""
    return (HEAD.format(name="cart_pole") + segment("cart", **CART) + segment("pole", **POLE)
            + joint("track", "ground", "cart", (0.1, 0.0, 0.0), type="slider", axis="x", initial_value=0.2)
            + joint("hinge", "cart", "pole", (0.0, 0.05, 0.0), initial_angle=-1.1))


def slider_chain() -> str:
    """Two sliders in series (along x, then along the in-plane diagonal 0.6 x + 0.8 y, given
    unnormalised as [3, 4, 0]) carrying a pendulum."""
    return (HEAD.format(name="slider_chain") + segment("cart", **CART) + segment("sled", **CART)
            + segment("pole", **POLE)
            + joint("first", "ground", "cart", (0.0, 0.0, 0.0), type="slider", axis="x", initial_value=-0.1)
            + joint("second", "cart", "sled", (0.05, 0.0, 0.0), type="slider", axis=[3, 4, 0], initial_value=0.3)
            + joint("hinge", "sled", "pole", (0.0, 0.0, 0.0), initial_angle=0.4))


def telescope() -> str:
    """A slider after a hinge: an arm whose second segment slides along the first (the slider's
    axis turns with its parent), with a hinged tip."""
    return (HEAD.format(name="telescope") + segment("arm", **POLE) + segment("sleeve", **CART)
            + segment("tip", **POLE)
            + joint("shoulder", "ground", "arm", (0.0, 0.0, 0.0), initial_angle=-0.7)
            + joint("extend", "arm", "sleeve", (0.2, 0.0, 0.0), type="slider", axis="x", initial_value=0.1)
            + joint("wrist", "sleeve", "tip", (0.1, 0.0, 0.0), initial_angle=0.5))


def planar_leg(kind: str = "planar") -> str:
    """A planar floating base (pelvis: rz, tx, ty) with a two-link leg (hip, knee). ``kind``
    ``"custom"`` writes the base as the equivalent custom joint."""
    if kind == "planar":
        base = joint("base", "ground", "pelvis", (0.0, 1.0, 0.0), type="planar", initial_value=[0.1, 0.2, -0.05])
    else:
        base = joint("base", "ground", "pelvis", (0.0, 1.0, 0.0), type="custom",
                     coordinates=["base_rz", "base_tx", "base_ty"], initial_value=[0.1, 0.2, -0.05],
                     transforms=[{"kind": "rotation", "axis": [0, 0, 1], "coordinate": "base_rz"},
                                 {"kind": "translation", "axis": [1, 0, 0], "coordinate": "base_tx"},
                                 {"kind": "translation", "axis": [0, 1, 0], "coordinate": "base_ty"}])
    return (HEAD.format(name=f"{kind}_leg") + segment("pelvis", **PELVIS) + segment("thigh", **THIGH)
            + segment("shank", **SHANK) + base
            + joint("hip", "pelvis", "thigh", HIP, initial_angle=0.3)
            + joint("knee", "thigh", "shank", KNEE, initial_angle=-0.6))


#: A knee whose translations follow natural cubic splines of its angle (as in gait2392's knee).
KNEE_ANGLES = [-2.0, -1.5, -1.0, -0.5, 0.0, 0.5]
KNEE_TX = [-0.003, 0.0015, 0.0041, 0.0041, 0.0021, -0.001]
KNEE_TY = [-0.4226, -0.4082, -0.399, -0.3976, -0.4, -0.4051]


def spline_knee(coupled: bool = False) -> str:
    """A thigh hinged at the hip, a shank on a custom knee: rotation about z by the knee angle,
    translations along x and y natural cubic splines of it. ``coupled`` writes the same knee
    with a second coordinate ``knee_tx`` driving the x translation, coupled to the angle by the
    same spline (a CoordinateCouplerConstraint)."""
    tx = {"type": "natural_cubic_spline", "x": KNEE_ANGLES, "y": KNEE_TX}
    ty = {"type": "natural_cubic_spline", "x": KNEE_ANGLES, "y": KNEE_TY}
    if coupled:
        knee = joint("knee", "thigh", "shank", (0.0, 0.0, 0.0), type="custom", coordinates=["knee_angle", "knee_tx"],
                     initial_value=[-0.6, 0.0],
                     transforms=[{"kind": "rotation", "axis": [0, 0, 1], "coordinate": "knee_angle"},
                                 {"kind": "translation", "axis": [1, 0, 0], "coordinate": "knee_tx"},
                                 {"kind": "translation", "axis": [0, 1, 0], "coordinate": "knee_angle",
                                  "function": ty}])
        coupler = ('\n[[couplers]]\nname = "knee_tx_of_angle"\ndependent = "knee_tx"\nindependent = "knee_angle"\n'
                   f"function = {_toml(tx)}\n")
    else:
        knee = joint("knee", "thigh", "shank", (0.0, 0.0, 0.0), type="custom", coordinates=["knee_angle"],
                     initial_value=-0.6,
                     transforms=[{"kind": "rotation", "axis": [0, 0, 1], "coordinate": "knee_angle"},
                                 {"kind": "translation", "axis": [1, 0, 0], "coordinate": "knee_angle", "function": tx},
                                 {"kind": "translation", "axis": [0, 1, 0], "coordinate": "knee_angle",
                                  "function": ty}])
        coupler = ""
    return (HEAD.format(name="spline_knee" + ("_coupled" if coupled else "")) + segment("thigh", **THIGH)
            + segment("shank", **SHANK) + joint("hip", "ground", "thigh", (0.0, 0.0, 0.0), initial_angle=0.4)
            + knee + coupler)


ARM = dict(mass=1.2, com=(0.15, 0.02, -0.01), inertia=(0.003, 0.02, 0.021))
FRAME = dict(location=(0.1, 0.2, 0.05), orientation=(0.3, -0.2, 0.5), child_location=(0.05, 0.0, 0.02),
             child_orientation=(0.1, 0.2, -0.3))
SLIDE_AXIS = (0.0, 0.6, 0.8)


def spatial_frames() -> str:
    """A custom joint with offset and turned frames on both sides (a lift along z, then yaw about
    z and roll about x), carrying a slider along an oblique axis: out of the plane."""
    arm = joint("shoulder", "ground", "arm", FRAME["location"], type="custom",
                coordinates=["lift", "yaw", "roll"], initial_value=[0.05, 0.4, -0.3],
                orientation=list(FRAME["orientation"]), child_location=list(FRAME["child_location"]),
                child_orientation=list(FRAME["child_orientation"]),
                transforms=[{"kind": "translation", "axis": [0, 0, 1], "coordinate": "lift"},
                            {"kind": "rotation", "axis": [0, 0, 1], "coordinate": "yaw"},
                            {"kind": "rotation", "axis": [1, 0, 0], "coordinate": "roll"}])
    return (HEAD.format(name="spatial_frames") + segment("arm", **ARM) + segment("sleeve", **CART) + arm
            + joint("extend", "arm", "sleeve", (0.3, 0.0, 0.0), type="slider", axis=list(SLIDE_AXIS),
                    initial_value=0.1))


#: The coordinate functions a custom knee may use, by name (issue 10's list).
KNEE_FUNCTIONS = {
    "natural_cubic_spline": {"type": "natural_cubic_spline", "x": KNEE_ANGLES, "y": KNEE_TX},
    "simm_spline": {"type": "simm_spline", "x": KNEE_ANGLES, "y": KNEE_TX},
    "linear": {"type": "linear", "slope": 0.03, "intercept": -0.01},
    "polynomial": {"type": "polynomial", "coefficients": [0.002, -0.01, 0.004, 0.001]},
    "multiplier": {"type": "multiplier", "scale": 1.5,
                   "function": {"type": "simm_spline", "x": KNEE_ANGLES, "y": KNEE_TY}},
}


def function_knee(function: str, spatial: bool = False) -> str:
    """A two-segment leg on a slider (a hip that moves along x), its knee a custom joint turned by
    0.8 × the knee angle (a linear function, slope ≠ 1) and translated along x and y by
    ``KNEE_FUNCTIONS[function]`` and a spline of the angle; a locked ankle carries a foot.
    ``spatial`` adds a roll of the knee about x by a polynomial of the angle."""
    rotations = [{"kind": "rotation", "axis": [0, 0, 1], "coordinate": "knee_angle",
                  "function": {"type": "linear", "slope": 0.8, "intercept": 0.0}}]
    if spatial:
        rotations.append({"kind": "rotation", "axis": [1, 0, 0], "coordinate": "knee_angle",
                          "function": {"type": "polynomial", "coefficients": [0.1, 0.05, 0.0]}})
    knee = joint("knee", "thigh", "shank", (0.0, -0.05, 0.0), type="custom", coordinates=["knee_angle"],
                 initial_value=-0.6,
                 transforms=[{"kind": "translation", "axis": [1, 0, 0], "coordinate": "knee_angle",
                              "function": KNEE_FUNCTIONS[function]},
                             {"kind": "translation", "axis": [0, 1, 0], "coordinate": "knee_angle",
                              "function": {"type": "natural_cubic_spline", "x": KNEE_ANGLES, "y": KNEE_TY}}]
                 + rotations)
    return (HEAD.format(name=f"{function}_knee" + ("_spatial" if spatial else "")) + segment("cart", **CART)
            + segment("thigh", **THIGH) + segment("shank", **SHANK) + segment("foot", **POLE)
            + joint("track", "ground", "cart", (0.0, 0.0, 0.0), type="slider", axis="x", initial_value=0.1)
            + joint("hip", "cart", "thigh", HIP, initial_angle=0.3) + knee
            + joint("ankle", "shank", "foot", (0.0, -0.4, 0.0), initial_angle=0.2, locked=True))
