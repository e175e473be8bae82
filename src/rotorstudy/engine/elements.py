"""Finite elements of a rotor-stator model: one class per element kind.

Conventions (SI units throughout)
---------------------------------
The engine axis is ``z``. A beam node has four DOFs ``(x, y, rx, ry)``: the
lateral translations and the small rotations about the ``x`` and ``y`` axes,
with ``ry = dx/dz`` and ``rx = -dy/dz`` (right-handed). A point mass (bearing
outer ring) has two DOFs ``(x, y)``. Spin is positive about ``+z``.

Each bending plane is treated with the textbook Timoshenko element in the
plane coordinates ``(w, w')``; the plane ``x-z`` uses ``(x, ry)`` and the plane
``y-z`` uses ``(y, -rx)``. The element matrices in node DOF order are
``T.T @ blockdiag(A_xz, A_yz) @ T`` with ``T`` the signed permutation
:func:`_plane_transform`.

Every element exposes ``dofs`` (a tuple of ``(node, direction)`` keys) and the
matrices it contributes, each square of size ``len(dofs)``: ``M()``, ``K()``,
``C()`` and ``G()``, where ``G`` is the gyroscopic matrix per unit spin speed
(rad/s) so that the equations of motion read
``M q'' + (C + sum_s Omega_s G_s) q' + K q = f``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BEAM_DIRECTIONS = ("x", "y", "rx", "ry")
POINT_DIRECTIONS = ("x", "y")


def shear_coefficient(nu: float, od: float, id_: float) -> float:
    """Cowper's shear coefficient of a hollow circular section.

    Parameters
    ----------
    nu : float
        Poisson's ratio.
    od, id_ : float
        Outer and inner diameter, m.
    """
    m = id_ / od
    m2 = m * m
    return 6.0 * (1.0 + nu) * (1.0 + m2) ** 2 / (
        (7.0 + 6.0 * nu) * (1.0 + m2) ** 2 + (20.0 + 12.0 * nu) * m2
    )


def _plane_transform() -> np.ndarray:
    """Map node DOFs ``(x1, y1, rx1, ry1, x2, ...)`` to plane coordinates.

    Returns the 8x8 signed permutation ``T`` with
    ``[x1, ry1, x2, ry2, y1, -rx1, y2, -rx2] = T @ q_element``.
    """
    t = np.zeros((8, 8))
    # plane x-z: (x, ry)
    t[0, 0] = 1.0
    t[1, 3] = 1.0
    t[2, 4] = 1.0
    t[3, 7] = 1.0
    # plane y-z: (y, -rx)
    t[4, 1] = 1.0
    t[5, 2] = -1.0
    t[6, 5] = 1.0
    t[7, 6] = -1.0
    return t


_T = _plane_transform()


def _both_planes(a: np.ndarray) -> np.ndarray:
    """Same 4x4 plane matrix in both bending planes, in node DOF order."""
    z = np.zeros((8, 8))
    z[:4, :4] = a
    z[4:, 4:] = a
    return _T.T @ z @ _T


def _cross_planes(a: np.ndarray) -> np.ndarray:
    """Skew coupling ``[[0, a], [-a, 0]]`` between the planes, node DOF order."""
    z = np.zeros((8, 8))
    z[:4, 4:] = a
    z[4:, :4] = -a
    return _T.T @ z @ _T


@dataclass(frozen=True)
class BeamElement:
    """Two-node Timoshenko beam with shear deformation and rotary inertia.

    Parameters
    ----------
    nodes : tuple of int
        Start and end node ids.
    length : float
        Element length, m.
    od, id_ : float
        Outer and inner diameter, m (``0 <= id_ < od``).
    E : float
        Young's modulus, Pa.
    nu : float
        Poisson's ratio.
    rho : float
        Density, kg/m^3.
    spinning : bool
        Whether the element spins with a spool (it then has a gyroscopic matrix).
    """

    nodes: tuple
    length: float
    od: float
    id_: float
    E: float
    nu: float
    rho: float
    spinning: bool = False

    @property
    def dofs(self) -> tuple:
        return tuple((n, d) for n in self.nodes for d in BEAM_DIRECTIONS)

    @property
    def area(self) -> float:
        """Cross-section area, m^2."""
        return np.pi / 4.0 * (self.od**2 - self.id_**2)

    @property
    def inertia(self) -> float:
        """Second moment of area about a diameter, m^4."""
        return np.pi / 64.0 * (self.od**4 - self.id_**4)

    @property
    def phi(self) -> float:
        """Shear deformation parameter ``12 E I / (kappa G A L^2)``."""
        g = self.E / (2.0 * (1.0 + self.nu))
        kappa = shear_coefficient(self.nu, self.od, self.id_)
        return 12.0 * self.E * self.inertia / (kappa * g * self.area * self.length**2)

    def _plane_stiffness(self) -> np.ndarray:
        L, p = self.length, self.phi
        c = self.E * self.inertia / ((1.0 + p) * L**3)
        return c * np.array(
            [
                [12.0, 6 * L, -12.0, 6 * L],
                [6 * L, (4 + p) * L**2, -6 * L, (2 - p) * L**2],
                [-12.0, -6 * L, 12.0, -6 * L],
                [6 * L, (2 - p) * L**2, -6 * L, (4 + p) * L**2],
            ]
        )

    def _plane_translational_mass(self) -> np.ndarray:
        L, p = self.length, self.phi
        m1 = 13 / 35 + 7 * p / 10 + p**2 / 3
        m2 = (11 / 210 + 11 * p / 120 + p**2 / 24) * L
        m3 = 9 / 70 + 3 * p / 10 + p**2 / 6
        m4 = -(13 / 420 + 3 * p / 40 + p**2 / 24) * L
        m5 = (1 / 105 + p / 60 + p**2 / 120) * L**2
        m6 = -(1 / 140 + p / 60 + p**2 / 120) * L**2
        c = self.rho * self.area * L / (1.0 + p) ** 2
        return c * np.array(
            [[m1, m2, m3, m4], [m2, m5, -m4, m6], [m3, -m4, m1, -m2], [m4, m6, -m2, m5]]
        )

    def _plane_rotary_mass(self) -> np.ndarray:
        """Rotary inertia matrix per unit ``rho * I`` factor included."""
        L, p = self.length, self.phi
        r1 = 6 / 5
        r2 = (1 / 10 - p / 2) * L
        r3 = (2 / 15 + p / 6 + p**2 / 3) * L**2
        r4 = (-1 / 30 - p / 6 + p**2 / 6) * L**2
        c = self.rho * self.inertia / ((1.0 + p) ** 2 * L)
        return c * np.array(
            [[r1, r2, -r1, r2], [r2, r3, -r2, r4], [-r1, -r2, r1, -r2], [r2, r4, -r2, r3]]
        )

    def M(self) -> np.ndarray:
        """Consistent mass matrix (translational + rotary inertia), kg."""
        return _both_planes(self._plane_translational_mass() + self._plane_rotary_mass())

    def K(self) -> np.ndarray:
        """Stiffness matrix, N/m (bending with shear deformation)."""
        return _both_planes(self._plane_stiffness())

    def C(self) -> np.ndarray:
        """No intrinsic damping: Rayleigh damping is set per component."""
        return np.zeros((8, 8))

    def G(self) -> np.ndarray:
        """Gyroscopic matrix per rad/s of spin, kg m^2 (zero if not spinning).

        The polar inertia per unit length of a circular section is ``2 rho I``,
        so the gyroscopic coupling is twice the rotary inertia matrix, applied
        between the bending planes.
        """
        if not self.spinning:
            return np.zeros((8, 8))
        return _cross_planes(2.0 * self._plane_rotary_mass())


@dataclass(frozen=True)
class Disk:
    """Rigid disk at a beam node.

    Parameters
    ----------
    node : int
    mass : float
        kg.
    Id : float
        Diametral moment of inertia, kg m^2.
    Ip : float
        Polar moment of inertia, kg m^2.
    spinning : bool
        Whether the disk spins (it then has a gyroscopic matrix).
    """

    node: int
    mass: float
    Id: float
    Ip: float
    spinning: bool = True

    @property
    def dofs(self) -> tuple:
        return tuple((self.node, d) for d in BEAM_DIRECTIONS)

    def M(self) -> np.ndarray:
        return np.diag([self.mass, self.mass, self.Id, self.Id])

    def K(self) -> np.ndarray:
        return np.zeros((4, 4))

    def C(self) -> np.ndarray:
        return np.zeros((4, 4))

    def G(self) -> np.ndarray:
        """Gyroscopic matrix per rad/s: ``Id rx'' + Ip Omega ry' = Mx``."""
        g = np.zeros((4, 4))
        if self.spinning:
            g[2, 3] = self.Ip
            g[3, 2] = -self.Ip
        return g


@dataclass(frozen=True)
class PointMass:
    """A lumped mass with two translational DOFs (a bearing outer ring)."""

    node: int
    mass: float

    @property
    def dofs(self) -> tuple:
        return tuple((self.node, d) for d in POINT_DIRECTIONS)

    def M(self) -> np.ndarray:
        return np.diag([self.mass, self.mass])

    def K(self) -> np.ndarray:
        return np.zeros((2, 2))

    def C(self) -> np.ndarray:
        return np.zeros((2, 2))

    def G(self) -> np.ndarray:
        return np.zeros((2, 2))


@dataclass(frozen=True)
class Spring:
    """Linear translational spring-damper between two nodes, or a node and ground.

    Parameters
    ----------
    nodes : tuple
        ``(a, b)`` node ids; ``b`` is ``None`` for a spring to ground.
    kx, ky : float
        Stiffness, N/m.
    cx, cy : float
        Viscous damping, N s/m.
    """

    nodes: tuple
    kx: float
    ky: float
    cx: float = 0.0
    cy: float = 0.0
    name: str = ""

    @property
    def dofs(self) -> tuple:
        return tuple((n, d) for n in self.nodes if n is not None for d in POINT_DIRECTIONS)

    def _pair(self, vx: float, vy: float) -> np.ndarray:
        local = np.diag([vx, vy])
        if self.nodes[1] is None:
            return local
        return np.block([[local, -local], [-local, local]])

    def M(self) -> np.ndarray:
        return np.zeros((len(self.dofs),) * 2)

    def K(self) -> np.ndarray:
        return self._pair(self.kx, self.ky)

    def C(self) -> np.ndarray:
        return self._pair(self.cx, self.cy)

    def G(self) -> np.ndarray:
        return np.zeros((len(self.dofs),) * 2)
