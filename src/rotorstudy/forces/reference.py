"""Readable NumPy/SciPy references of the force kernels, for tests only.

They follow the paper's equations literally (one ``cos``/``sin`` per rolling
element or blade, quadrature of the film pressure) and share no code with
:mod:`rotorstudy.forces.kernels`.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import quad


def bearing_force_reference(x, y, t, omega, n_rolling, c_b, clearance, r_inner, r_outer, exponent):
    """Eqs (1)-(5): force on the rotor is minus the paper's F_b (its force on the ring)."""
    omega_cage = omega * r_inner / (r_outer + r_inner)
    beta = omega_cage * t + 2.0 * np.pi / n_rolling * np.arange(n_rolling)
    delta = x * np.cos(beta) + y * np.sin(beta) - clearance
    load = np.where(delta > 0.0, c_b * np.clip(delta, 0.0, None) ** exponent, 0.0)
    fb_x = np.sum(load * np.cos(beta))
    fb_y = np.sum(load * np.sin(beta))
    return -fb_x, -fb_y


def sfd_pressure_reference(theta, x, y, vx, vy, mu, length, clearance):
    """Film pressure integrated over the damper length, cavitated (pi film), N/m.

    Multiplied by the radius and integrated over the angle it gives the force.
    """
    h = clearance - x * np.cos(theta) - y * np.sin(theta)
    squeeze = vx * np.cos(theta) + vy * np.sin(theta)  # = -dh/dt
    p = mu * length**3 * squeeze / h**3  # int (6 mu / h^3)(L^2/4 - z^2) dz * (-dh/dt)
    return np.maximum(p, 0.0)


def sfd_force_reference(x, y, vx, vy, mu, radius, length, clearance, epsabs=0.0, epsrel=1e-11):
    """Brute-force quadrature of the positive film pressure over the whole circle."""
    def comp(fn):
        # split at the two points where the squeeze velocity changes sign
        psi = np.arctan2(vy, vx)
        pts = sorted(p for p in ((psi - np.pi / 2) % (2 * np.pi), (psi + np.pi / 2) % (2 * np.pi))
                     if 1e-9 < p < 2 * np.pi - 1e-9)
        val, _ = quad(
            lambda th: fn(th) * sfd_pressure_reference(th, x, y, vx, vy, mu, length, clearance),
            0.0, 2 * np.pi, points=pts or None, limit=400, epsabs=epsabs, epsrel=epsrel,
        )
        return val

    fx = -radius * comp(np.cos)
    fy = -radius * comp(np.sin)
    return fx, fy


def rub_force_reference(x, y, t, omega, n_blades, k_c, friction, gap, depth, angle, half_width):
    """Eqs (11)-(18) with the deformation zone's angle difference wrapped to (-pi, pi]."""
    theta_b = 2.0 * np.pi * np.arange(1, n_blades + 1) / n_blades + omega * t
    diff = np.angle(np.exp(1j * (theta_b - angle)))
    local_gap = np.where(
        np.abs(diff) <= half_width,
        gap - depth * (0.5 + 0.5 * np.cos(np.pi * diff / half_width)),
        gap,
    )
    d = x * np.cos(theta_b) + y * np.sin(theta_b) - local_gap
    fn = 0.5 * k_c * (np.abs(d) + d)  # eq (14)
    ft = friction * fn * np.sign(omega)  # eq (17), against the sense of rotation
    fx = np.sum(-fn * np.cos(theta_b) + ft * np.sin(theta_b))  # eqs (13), (16), (18)
    fy = np.sum(-fn * np.sin(theta_b) - ft * np.cos(theta_b))
    return fx, fy
