"""The same plant in JAX, physics only: what a performance-minded user would write instead
of our env. ``jit`` + ``vmap`` over N states; each control step is `substeps` RK4 steps of
the reduced dynamics (eq 19) with the constant reduced inertia S^T M S and the closed-form
bias (docs/model.md §2), no sensors, geometry, checks or metrics.

Used by benchmarks/vector_throughput.py; JAX is a benchmark-only dependency
(requirements-bench.txt).
"""

from __future__ import annotations

import time

import numpy as np


def reduced_inertia(p) -> np.ndarray:
    """S^T M S of eq (18) at φ = 0 (it does not depend on q)."""
    m = p.m_c + 2 * p.m_w
    inertia = p.i_c + 2 * p.m_w * (p.b**2 + p.d**2) + 2 * p.i_m
    k = p.m_w * p.d
    c = p.r_w / (2 * p.b)
    mm = np.array(
        [
            [m, 0, 0, 0, 0],
            [0, m, -k, 0, 0],
            [0, -k, inertia, 0, 0],
            [0, 0, 0, p.i_w, 0],
            [0, 0, 0, 0, p.i_w],
        ]
    )
    s = np.array([[c * p.b, c * p.b], [c * p.d, -c * p.d], [c, -c], [1, 0], [0, 1]])
    return s.T @ mm @ s


def make_step(p, dt: float, substeps: int):
    """A jitted, vmapped control step: (states (N, 9), torques (N, 3)) -> states."""
    import jax
    import jax.numpy as jnp

    jax.config.update("jax_enable_x64", True)
    inv = jnp.asarray(np.linalg.inv(reduced_inertia(p)))
    c = p.r_w / (2 * p.b)
    m = p.m_c + 2 * p.m_w
    k, md = p.m_w * p.d, m * p.d
    d_m, c_m = p.d_slider / p.j_slider, p.r_p / p.j_slider

    def deriv(x, tau):
        phi, eta_r, eta_l, dx = x[2], x[5], x[6], x[8]
        v = 0.5 * p.r_w * (eta_r + eta_l)
        w = c * (eta_r - eta_l)
        common = c * p.b * (k - md) * w * w
        diff = c * (md - k) * w * v
        acc = inv @ jnp.array([tau[0] - common - diff, tau[1] - common + diff])
        s, co = jnp.sin(phi), jnp.cos(phi)
        return jnp.array(
            [
                v * co - p.d * w * s,
                v * s + p.d * w * co,
                w,
                eta_r,
                eta_l,
                acc[0],
                acc[1],
                dx,
                -d_m * dx + c_m * tau[2],
            ]
        )

    def rk4(x, tau):
        k1 = deriv(x, tau)
        k2 = deriv(x + 0.5 * dt * k1, tau)
        k3 = deriv(x + 0.5 * dt * k2, tau)
        k4 = deriv(x + dt * k3, tau)
        return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def control_step(x, tau):
        return jax.lax.fori_loop(0, substeps, lambda _, y: rk4(y, tau), x)

    return jax.jit(jax.vmap(control_step))


def throughput(n: int, steps: int, p, dt: float = 0.01, substeps: int = 10, seed: int = 0) -> float:
    """Env-steps/s of the JAX peer at N envs (compile time excluded)."""
    import jax.numpy as jnp

    step = make_step(p, dt, substeps)
    rng = np.random.default_rng(seed)
    x = jnp.asarray(np.tile([0.265, 0.245, np.pi / 2, 0, 0, 0, 0, 0.175, 0], (n, 1)))
    torques = [jnp.asarray(rng.uniform(-0.005, 0.005, (n, 3)) * [1, 1, 4000]) for _ in range(steps)]
    x = step(x, torques[0]).block_until_ready()  # compile
    t0 = time.perf_counter()
    for tau in torques:
        x = step(x, tau)
    x.block_until_ready()
    return n * steps / (time.perf_counter() - t0)
