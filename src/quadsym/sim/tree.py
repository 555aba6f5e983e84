"""The machine as a tree of rigid links, from the derivation's own layout.

The generated leg kinematics (``generated/leg_kinematics.py``, from ``derive/geometry.py``)
gives every mass element's position in the body frame; this module only says which link
each element rides on and collects the links' masses and inertias at one reference pose.
A leg is six links in a tree below the body, its pantograph loop closed by two point constraints:

    body -- z slider (slide z_A) -- bar 2 (hinges phi about z, then beta about n)
                                      |-- bar 1 (hinge at C7): foot C5, joint C6
                                      '-- bar 3 (hinge at C8) -- bar 4 (hinge at D)
         -- x slider (slide x_D): hinge D
    loop: bar 3's end D on the x slider's D; bar 4's end C6 on bar 1's C6.

Every link's frame is the body frame's orientation at the reference pose, so the
offsets below are plain body-frame differences there.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from quadsym.dynamics.kinematics import leg_kinematics_grid
from quadsym.generated import leg_kinematics as kin
from quadsym.model.robot import MASS_FIELDS, Robot

# The mass elements in the derivation's order (m1 .. m10): the outputs with a position.
ELEMENTS = tuple(name[: -len("_px")] for name in kin.OUTPUTS if name.endswith("_px"))
# Which link carries each element (a joint particle rides on one of the links it joins).
ELEMENT_LINK = {
    "bar1_C7_C5": "bar1",
    "bar2_A_C7": "bar2",
    "bar3_C8_D": "bar3",
    "bar4_D_C6": "bar4",
    "foot_C5": "bar1",
    "joint_C6": "bar1",
    "joint_C7": "bar2",
    "joint_C8": "bar2",
    "slider_xy_C9": "x_slider",
    "slider_z_C10": "z_slider",
}
LINKS = ("z_slider", "bar2", "bar1", "bar3", "bar4", "x_slider")
# A bar element's name carries its end points: bar<k>_<P>_<Q>.
BAR_NAME = re.compile(r"^bar\d+_(\w+?)_(\w+)$")
# Every link gets this much isotropic rotational inertia on top of its own [kg m^2]: the
# engine needs positive inertia, and a slender bar has none about its own axis nor a
# particle about any.  It is 1e-7 of the smallest bar's transverse inertia in the paper's
# robot (tests/test_mjcf.py counts it in the whole robot's inertia).
INERTIA_FLOOR = 1e-9


@dataclass(frozen=True)
class Link:
    """One rigid link of a leg at the reference pose, in the body frame's axes."""

    name: str
    origin: np.ndarray  # (3,) the link's frame origin in the body frame [m]
    mass: float  # [kg]
    centre: np.ndarray  # (3,) its centre of mass, relative to its origin [m]
    inertia: np.ndarray  # (3, 3) about its centre of mass [kg m^2]


@dataclass(frozen=True)
class LegTree:
    """One leg at the reference pose: its links, angles and the loop's points."""

    links: dict  # name -> Link
    points: dict  # "A", "D", "C5" .. "C8" -> (3,) in the body frame [m]
    phi: float  # the leg-plane angle [rad]
    alpha: float
    beta: float
    normal: np.ndarray  # (3,) n, the axis the bars turn about
    x_D: float
    z_A: float


def element_masses(robot: Robot) -> dict:
    """Each element's mass [kg]: m1 .. m10 in the derivation's order."""
    return {name: getattr(robot, field) for name, field in zip(ELEMENTS, MASS_FIELDS)}


def leg_trees(robot: Robot, sliders: np.ndarray) -> tuple:
    """The four legs' trees at the slider states ``sliders`` (4, 6) (rows as Result.sliders)."""
    kinematics = leg_kinematics_grid(robot, np.ascontiguousarray(sliders[None, :, :], dtype=np.float64))
    masses = element_masses(robot)
    trees = []
    for leg in range(4):

        def position(name, leg=leg):
            return np.array([kinematics[f"{name}_p{axis}"][leg, 0] for axis in "xyz"])

        x_D, z_A = float(sliders[leg, 0]), float(sliders[leg, 3])
        points = {
            "A": np.array([robot.x_A[leg], robot.y_A[leg], z_A]),
            "D": np.array([x_D, robot.y_D[leg], robot.z_D]),
            "C5": position("foot_C5"),
            "C6": position("joint_C6"),
            "C7": position("joint_C7"),
            "C8": position("joint_C8"),
        }
        phi = float(kinematics["phi"][leg, 0])
        origins = {
            "z_slider": points["A"],
            "bar2": points["A"],
            "bar1": points["C7"],
            "bar3": points["C8"],
            "bar4": points["D"],
            "x_slider": points["D"],
        }
        links = {}
        for link in LINKS:
            parts = [(name, masses[name], position(name)) for name in ELEMENTS if ELEMENT_LINK[name] == link]
            links[link] = collect_link(link, origins[link], parts, points)
        trees.append(
            LegTree(
                links=links,
                points=points,
                phi=phi,
                alpha=float(kinematics["alpha"][leg, 0]),
                beta=float(kinematics["beta"][leg, 0]),
                normal=np.array([-np.sin(phi), np.cos(phi), 0.0]),
                x_D=x_D,
                z_A=z_A,
            )
        )
    return tuple(trees)


def collect_link(name: str, origin: np.ndarray, parts, points: dict) -> Link:
    """A link from its elements (name, mass, position): particles, and slender bars
    (J = m L^2 / 12 about every axis across the bar, none along it)."""
    mass = sum(m for _, m, _ in parts)
    centre = sum(m * p for _, m, p in parts) / mass if mass > 0 else np.zeros(3)
    inertia = INERTIA_FLOOR * np.eye(3)
    for element, m, p in parts:
        offset = p - centre
        inertia = inertia + m * (offset @ offset * np.eye(3) - np.outer(offset, offset))
        bar = BAR_NAME.match(element)
        if bar:
            start, end = points[bar.group(1)], points[bar.group(2)]
            if not np.allclose((start + end) / 2, p, atol=1e-12):
                raise AssertionError(f"{element}'s centroid is not the midpoint of {bar.group(1)}-{bar.group(2)}")
            axis = end - start
            length = float(np.linalg.norm(axis))
            axis = axis / length
            inertia = inertia + m * length**2 / 12 * (np.eye(3) - np.outer(axis, axis))
    return Link(name=name, origin=origin, mass=mass, centre=centre - origin, inertia=inertia)


def body_box(robot: Robot) -> np.ndarray:
    """Half-sizes (x, y, z) [m] of the box that stands for the body: it spans the hinges
    A (x) and D (y), a support stroke beyond them along x, down to z_D and as far above.
    Only its rotational inertia depends on it, which the model never needs (the body
    does not rotate) but the engine does."""
    return np.array(
        [
            max(abs(x) for x in robot.x_A) + robot.l / 2,
            max(abs(y) for y in robot.y_D),
            abs(robot.z_D),
        ]
    )


def box_inertia(mass: float, half_sizes: np.ndarray) -> np.ndarray:
    """Principal moments of a uniform box [kg m^2]."""
    a, b, c = 2 * half_sizes
    return mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
