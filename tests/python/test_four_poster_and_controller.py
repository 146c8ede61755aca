"""SuspensionController and FourPosterRoad in fmpy, against physics written here from the spec.

Controller ("Optimization of mechatronic systems: application to a modern car equipped with a
semi-active suspension", section 5, in this project's reading), reimplemented with numpy:

    a_m = pinv(G) a,  G rows [1, y_i, -x_i]                      (least squares)
    v_m <- exp(-w h) v_m + (1 - exp(-w h)) / w * a_m,  w = 2 pi f_cut   (exact ZOH step)
    F_h = -K_h v_h,  M_r = -K_r v_r,  M_p = -K_p v_p - K_pp a_p
    f = pinv(G).T [F_h, M_r, M_p],  F_req = -f
    i = clip(g^-1(F_req, v_reg) if F_req v > 0 else i_min, + i_bias, to [i_min, i_max])

fmpy's timing (hosts.py): row k >= 1 is read after the doStep from t_{k-1}, which held the
inputs of t_{k-1}; the currents there are those of the integrator state at t_k and the inputs
of t_{k-1}.  Row 0: the state at rest and the inputs of t_0.

Road: type 0's largest |z| over the run is road_amplitude; its rate output is the derivative of
its height; type 1's RMS is the integral of the ISO 8608 class PSD over the band, and its rear
posts repeat the front ones wheelbase/speed later.
"""

from __future__ import annotations

import numpy as np
import pytest

import hosts

CORNERS = ["FL", "FR", "RL", "RR"]
X = np.array([1.271643072, 1.271643072, -1.571356928, -1.571356928])
Y = np.array([0.53, -0.53, 0.54, -0.54])
GAINS = {"K_heave": 13000.0, "K_roll": 7400.0, "K_pitch": 24000.0, "f_cut": 0.25, "K_pitch_p": 0.0,
         "i_bias": 0.1}


def packed(fmu_dir, model):
    p = fmu_dir / f"{model}.fmu"
    if not p.is_file():
        pytest.fail(f"{p} is missing: `cargo run --release -- pack` must write it")
    return p


@pytest.fixture(scope="module")
def controller_fmu(fmu_dir):
    return packed(fmu_dir, "SuspensionController")


@pytest.fixture(scope="module")
def road_fmu(fmu_dir):
    return packed(fmu_dir, "FourPosterRoad")


def inverse_current(f_req, v, bias):
    """Closed-form inverse of the reference CVSA map (affine in the current), v_eps 0.01."""
    v_reg = np.where(v >= 0.0, np.maximum(v, 0.01), np.minimum(v, -0.01))
    th = np.tanh(v_reg / 0.1)
    s = np.where(v_reg >= 0.0, 1.0, 0.5)
    u = (f_req / s - 400.0 * th - 800.0 * v_reg) / (2600.0 * th + 2200.0 * v_reg)
    command = np.where(f_req * v > 0.0, 0.3 + 1.3 * np.clip(u, 0.0, 1.0), 0.3)
    return np.clip(command + bias, 0.3, 1.6)


def reference_currents(a, v, h, gains):
    """Rows as fmpy records them: a, v are (n + 1, 4) input samples."""
    g = np.column_stack([np.ones(4), Y, -X])
    p = np.linalg.pinv(g)
    w = 2 * np.pi * gains["f_cut"]
    decay, gain = np.exp(-w * h), (1 - np.exp(-w * h)) / w
    k_modal = np.array([gains["K_heave"], gains["K_roll"], gains["K_pitch"]])

    def currents(state, a_k, v_k):
        a_m = p @ a_k
        demand = -k_modal * state
        demand[2] -= gains["K_pitch_p"] * a_m[2]
        f = p.T @ demand
        return inverse_current(-f, v_k, gains["i_bias"])

    state = np.zeros(3)
    rows = [currents(state, a[0], v[0])]
    for k in range(1, len(a)):
        state = decay * state + gain * (p @ a[k - 1])
        rows.append(currents(state, a[k - 1], v[k - 1]))
    return np.array(rows)


def test_controller_currents_follow_the_papers_law(controller_fmu):
    h, n = 1e-3, 3000
    t = np.arange(n + 1) * h
    # A rigid body heaving, rolling and pitching (1.3, 1.9, 1.5 Hz), dampers moving with it.
    heave, roll, pitch = 4.0 * np.sin(2 * np.pi * 1.3 * t), 6.0 * np.sin(2 * np.pi * 1.9 * t + 1), \
        3.0 * np.sin(2 * np.pi * 1.5 * t + 2)
    a = heave[:, None] + roll[:, None] * Y - pitch[:, None] * X
    v = 0.08 * np.cos(2 * np.pi * np.array([1.3, 1.9, 1.5, 1.1]) * t[:, None])
    for gains in (GAINS, {**GAINS, "K_pitch_p": 400.0, "f_cut": 0.6, "i_bias": 0.0}):
        inputs = {f"a_body_{c}": a[:, j] for j, c in enumerate(CORNERS)}
        inputs.update({f"v_rattle_{c}": v[:, j] for j, c in enumerate(CORNERS)})
        outputs = [f"i_valve_{c}" for c in CORNERS]
        res = hosts.run_fmpy(controller_fmu, h, n, outputs, start_values=gains, inputs=inputs)
        fmu = np.column_stack([res[o] for o in outputs])
        expected = reference_currents(a, v, h, gains)
        np.testing.assert_allclose(fmu, expected, rtol=0, atol=1e-9)
        floor = 0.3 + gains["i_bias"]
        active = np.mean(fmu > floor + 1e-6)
        assert 0.2 < active < 0.8, f"the skyhook acts on {active:.0%} of the samples"


def test_controller_passive_mode_outputs_i_passive(controller_fmu):
    h, n = 1e-3, 500
    t = np.arange(n + 1) * h
    inputs = {f"a_body_{c}": 5 * np.sin(7 * t + j) for j, c in enumerate(CORNERS)}
    inputs.update({f"v_rattle_{c}": 0.3 * np.cos(5 * t + j) for j, c in enumerate(CORNERS)})
    outputs = [f"i_valve_{c}" for c in CORNERS]
    res = hosts.run_fmpy(controller_fmu, h, n, outputs,
                         start_values={"controller_mode": 0, "i_passive": 1.2}, inputs=inputs)
    for o in outputs:
        np.testing.assert_array_equal(res[o], 1.2)


def road_run(road_fmu, h, n, start_values):
    outputs = [f"{q}_road_{c}" for q in ("z", "dz") for c in CORNERS]
    res = hosts.run_fmpy(road_fmu, h, n, outputs, start_values=start_values)
    z = np.column_stack([res[f"z_road_{c}"] for c in CORNERS])
    dz = np.column_stack([res[f"dz_road_{c}"] for c in CORNERS])
    return res["time"], z, dz


@pytest.mark.parametrize("amplitude, seed", [(0.042, 1), (0.03, 12345)])
def test_white_noise_road_peaks_at_road_amplitude(road_fmu, amplitude, seed):
    h, n = 1e-3, 12000
    t, z, dz = road_run(road_fmu, h, n, {"road_amplitude": amplitude, "road_seed": seed})
    peak = np.max(np.abs(z))
    # Sampled at 1 ms, the continuous peak can hide between samples by a hair.
    assert amplitude * 0.995 < peak <= amplitude * (1 + 1e-12), f"max |z| = {peak}"
    np.testing.assert_array_equal(z[0], 0.0)
    np.testing.assert_array_equal(dz[0], 0.0)
    # Four different signals.
    corr = np.corrcoef(z[2000:].T)
    assert np.all(np.abs(corr[np.triu_indices(4, 1)]) < 0.999)


def test_white_noise_road_rate_is_the_derivative_of_its_height(road_fmu):
    # The rate is broadband up to the 20 Hz rig, so central differences need a fine grid
    # (20 us); across a noise sample (every 1 ms) the curvature steps, which costs them
    # about h |step of z''| / 4, some 1e-3 of the peak rate.
    h, n = 2e-5, 25000
    t, z, dz = road_run(road_fmu, h, n, {})
    fd = (z[2:] - z[:-2]) / (2 * h)
    err = np.max(np.abs(fd - dz[1:-1])) / np.max(np.abs(dz))
    assert err < 4e-3, f"dz differs from the derivative of z by {err:.2e} of its peak"


def test_iso_road_rms_is_the_class_psd_integral(road_fmu):
    for road_class in (2, 5):
        h, n = 0.02, 10000
        t, z, dz = road_run(road_fmu, h, n, {"road_type": 1, "road_class": road_class})
        gd0 = 16e-6 * 4.0 ** road_class
        expected = np.sqrt(gd0 * 0.1 ** 2 * (1 / 0.011 - 1 / 2.83))
        rms = np.sqrt(np.mean(z[t > 2.0, :2] ** 2, axis=0))
        # 200 s: the finite run leaves about 1 % (the longest wave, 0.011 cycles/m, takes 4.5 s).
        np.testing.assert_allclose(rms, expected, rtol=0.03,
                                   err_msg=f"class {'ABCDEFGH'[road_class]}: RMS vs PSD integral")


def test_iso_road_rear_posts_follow_the_front_a_wheelbase_later(road_fmu):
    h, n = 5e-5, 10000
    t, z, dz = road_run(road_fmu, h, n, {"road_type": 1, "speed": 20.0, "wheelbase": 2.843})
    lag = 2843  # 2.843 m / 20 m/s = 0.14215 s
    np.testing.assert_allclose(z[lag:, 2], z[:-lag, 0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(z[lag:, 3], z[:-lag, 1], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(z[:lag, 2:], 0.0)
