"""The CVSA damper written from the specification, independently of the Rust code: the
reference of tests/python/test_cvsa_damper.py and test_third_party_fmu.py.

The model (VEHICLE_DATA.md section 3 and section 1.5):

    u     = (i_sat - i_min) / (i_max - i_min),      i_sat = clip(i, i_min, i_max)
    F_map = s(v) * [F_k(u) tanh(v/v_k) + c_h(u) v],  s = 1 (v >= 0), kappa_c (v < 0)
    F     = F_map + k_es (x - stroke_rebound)      if x >  stroke_rebound
                  + k_es (x + stroke_compression)  if x < -stroke_compression
    P     = F_map * v
    inverse (the clipped inverse actuator model of the semi-active car paper, section 5, in the
    project's data, VEHICLE_DATA.md section 1.5):
             v_reg = sign(v) max(|v|, v_eps);
             F_req v > 0: u = (F_req/s - F_k0 th - c_h0 v_reg) / ((F_k1-F_k0) th + (c_h1-c_h0) v_reg),
                          th = tanh(v_reg/v_k), i = i_min + (i_max - i_min) clip(u, 0, 1)
             otherwise (not dissipative, and at rest, v = 0) i = i_min
"""

from __future__ import annotations

import numpy as np

DEFAULTS = {
    "knee_force_soft": 400.0, "knee_force_hard": 3000.0, "slope_soft": 800.0, "slope_hard": 3000.0,
    "knee_velocity": 0.1, "compression_ratio": 0.5, "current_min": 0.3, "current_max": 1.6,
    "velocity_regularisation": 0.01, "stroke_rebound": 0.1, "stroke_compression": 0.1,
    "end_stop_stiffness": 5.0e5,
}


def reference(x, v, i, f_req, p=None):
    """Outputs of the CVSA damper, written from the spec (numpy, elementwise)."""
    p = {**DEFAULTS, **(p or {})}
    x, v, i, f_req = (np.asarray(a, dtype=float) for a in (x, v, i, f_req))
    i_min, i_max = p["current_min"], p["current_max"]
    fk0, fk1, c0, c1 = p["knee_force_soft"], p["knee_force_hard"], p["slope_soft"], p["slope_hard"]
    vk, kc = p["knee_velocity"], p["compression_ratio"]

    i_sat = np.clip(i, i_min, i_max)
    u = (i_sat - i_min) / (i_max - i_min)
    s = np.where(v >= 0.0, 1.0, kc)
    f_map = s * ((fk0 + (fk1 - fk0) * u) * np.tanh(v / vk) + (c0 + (c1 - c0) * u) * v)
    k_es, xr, xc = p["end_stop_stiffness"], p["stroke_rebound"], p["stroke_compression"]
    f = f_map + np.where(x > xr, k_es * (x - xr), 0.0) + np.where(x < -xc, k_es * (x + xc), 0.0)

    # v_reg enters only where F_req v > 0, so v != 0 there and its sign is that of v
    v_reg = np.sign(v) * np.maximum(np.abs(v), p["velocity_regularisation"])
    s_reg = np.where(v_reg >= 0.0, 1.0, kc)
    th = np.tanh(v_reg / vk)
    with np.errstate(divide="ignore", invalid="ignore"):  # v = 0: 0/0, discarded by the where
        u_req = (f_req / s_reg - fk0 * th - c0 * v_reg) / ((fk1 - fk0) * th + (c1 - c0) * v_reg)
    i_req = np.where(f_req * v > 0.0, i_min + (i_max - i_min) * np.clip(u_req, 0.0, 1.0), i_min)
    return {"force": f, "current_for_request": i_req, "power_dissipated": f_map * v, "current_applied": i_sat}
