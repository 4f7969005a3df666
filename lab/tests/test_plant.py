# SPDX-License-Identifier: MIT
"""The simulated electropneumatic bench: orifice law, geometry, force
balance, sensor, and the position controller's tracking under parameter
variations (short runs)."""

import math

import numpy as np
import pytest

from sidiff_lab.plant import BenchParams, ControllerParams, Scenario, SensorParams, simulate
from sidiff_lab.plant import model
from sidiff_lab.plant.simulation import parameter_vector

B = BenchParams()


def _flow(p_up, p_dn, C=1.5e-8, b=0.3, T=293.0):
    return model.iso6358(p_up, p_dn, C, b, 1.185, 293.15, T)


def test_geometry_matches_the_paper():
    # Through-rod cylinder, piston 80 mm, rod 25 mm: S = 4.536e-3 m²; the
    # paper's 2720 N is 6 bar × S = 2721 N. With 7 bar absolute supply and
    # 1.013 bar exhaust the largest force is S·5.987 bar = 2716 N.
    assert B.area_m2 == pytest.approx(4.536e-3, rel=1e-3)
    assert 6e5 * B.area_m2 == pytest.approx(2721.0, abs=1.0)
    assert B.max_force_N == pytest.approx(2716.0, abs=2.0)


def test_iso6358_orifice_law():
    ps = 7e5
    # Choked below the critical ratio: the flow does not depend on p_dn.
    assert _flow(ps, 1e5) == pytest.approx(_flow(ps, 2e5), rel=1e-15)
    assert _flow(ps, 1e5) == pytest.approx(1.5e-8 * 1.185 * ps * math.sqrt(293.15 / 293.0), rel=1e-12)
    # Continuous at b and at the laminar threshold, zero at equal pressures, antisymmetric.
    b = 0.3
    assert _flow(ps, ps * b * (1 + 1e-12)) == pytest.approx(_flow(ps, ps * b), rel=1e-9)
    x = model.X_LAMINAR
    assert _flow(ps, ps * x * (1 + 1e-12)) == pytest.approx(_flow(ps, ps * x * (1 - 1e-12)), rel=1e-6)
    assert _flow(ps, ps) == 0.0
    assert _flow(3e5, 5e5) == -_flow(5e5, 3e5)
    # Subsonic flow decreases as the downstream pressure rises.
    q = [_flow(ps, r * ps) for r in np.linspace(0.31, 0.999, 50)]
    assert all(a > c for a, c in zip(q, q[1:]))


@pytest.fixture(scope="module")
def nominal():
    return simulate(scenario=Scenario(duration_s=30.0), seed=3)


def test_acceleration_is_the_derivative_of_velocity(nominal):
    # The logged acceleration comes from the force balance at the sample
    # instant; the velocity change over the next 1 ms integrates it over ten
    # 0.1 ms plant steps, during which it varies (control noise, friction),
    # so the two agree closely but not exactly (measured: correlation 0.98,
    # median mismatch 30 % of the median |Δv|).
    r = nominal
    dv = np.diff(r.v)
    a_dt = r.a[1:] * r.period_s
    assert np.corrcoef(dv, a_dt)[0, 1] > 0.95
    assert np.median(np.abs(dv - a_dt)) < 0.5 * np.median(np.abs(dv))


def test_pressures_stay_physical(nominal):
    r = nominal
    for p in (r.p_P, r.p_N):
        assert np.all(p > B.atmosphere_Pa * 0.99) and np.all(p < B.supply_Pa * 1.01)
    assert np.all(np.abs(r.u) <= 1.0)


def test_sensor_quantisation_and_noise():
    q = 1e-5
    r = simulate(sensor=SensorParams(noise_std_m=0.0, quantisation_m=q), scenario=Scenario(duration_s=5.0))
    assert np.allclose(r.y_meas / q, np.round(r.y_meas / q), atol=1e-6)
    assert np.max(np.abs(r.y_meas - r.y)) <= q / 2 + 1e-12
    sigma = 2e-5
    r = simulate(sensor=SensorParams(noise_std_m=sigma, quantisation_m=0.0), scenario=Scenario(duration_s=30.0))
    # 30 001 samples: the sample std is within a few 0.4 % standard errors of σ.
    assert np.std(r.y_meas - r.y) == pytest.approx(sigma, rel=0.03)


def test_seeds_are_reproducible_and_distinct():
    a = simulate(scenario=Scenario(duration_s=3.0), seed=1)
    b = simulate(scenario=Scenario(duration_s=3.0), seed=1)
    c = simulate(scenario=Scenario(duration_s=3.0), seed=2)
    assert np.array_equal(a.y_meas, b.y_meas) and np.array_equal(a.y, b.y)
    assert not np.array_equal(a.y_meas, c.y_meas)


def test_end_stops_hold_the_piston_in_the_stroke():
    r = simulate(scenario=Scenario(duration_s=30.0, amplitude_m=0.15, omega_rad_s=0.5))
    assert np.max(np.abs(r.y)) <= B.stroke_m / 2 + 1e-12
    assert np.max(np.abs(r.y)) == pytest.approx(B.stroke_m / 2)


def test_stick_slip_shows_in_the_acceleration():
    # Karnopp friction: the piston sticks at velocity reversals (v exactly 0
    # for a while) and the force-balance acceleration jumps when it breaks
    # away; without friction it never sticks.
    clean = SensorParams(noise_std_m=0.0, quantisation_m=0.0)  # no sensor noise shaking the loop
    k = simulate(sensor=clean, scenario=Scenario(duration_s=60.0, friction="karnopp"))
    o = simulate(sensor=clean, scenario=Scenario(duration_s=60.0, friction="off"))
    assert np.mean(k.v == 0.0) > 0.02
    assert np.mean(o.v[1:] == 0.0) == 0.0
    assert np.max(np.abs(k.a[k.t > 5])) > 10 * np.max(np.abs(o.a[o.t > 5]))


VARIATIONS = [("nominal", {})] + [(f"{k}x{f}", {k: f}) for k in
                                  ("mass_kg", "viscous_N_s_per_m", "dead_volume_m3", "valve_gain")
                                  for f in (0.5, 1.5)]


@pytest.mark.parametrize("friction", ["karnopp", "off"])
@pytest.mark.parametrize("name,factors", VARIATIONS, ids=[v[0] for v in VARIATIONS])
def test_controller_tracks_under_parameter_variations(friction, name, factors):
    # The controller keeps its nominal design; the plant varies by ±50 %.
    # "Well under 1 mm RMS": we require 0.5 mm after the first 5 s of a 30 s
    # run (measured worst: 0.27 mm with Karnopp friction, 0.015 mm without).
    r = simulate(bench=B.varied(**factors), scenario=Scenario(duration_s=30.0, friction=friction), seed=0)
    assert r.tracking_rms(5.0) < 5e-4


@pytest.mark.parametrize("scenario", [
    Scenario(duration_s=30.0, disturbance="none"),
    Scenario(duration_s=80.0, disturbance="step"),
    Scenario(duration_s=30.0, disturbance="constant"),
    Scenario(duration_s=30.0, perturbation_cylinder=True),
    Scenario(duration_s=30.0, temperature_drift_K=15.0, temperature_tau_s=10.0),
    Scenario(duration_s=30.0, friction="tanh"),
], ids=["no-disturbance", "smooth-step", "constant", "second-cylinder", "temperature-drift", "tanh-friction"])
def test_controller_tracks_in_every_scenario(scenario):
    r = simulate(scenario=scenario)
    assert r.tracking_rms(5.0) < 5e-4


def test_valve_lag_and_full_state_options():
    lag = simulate(bench=BenchParams(valve_time_constant_s=3e-3), scenario=Scenario(duration_s=30.0))
    assert lag.tracking_rms(5.0) < 5e-4
    # Full state (true y, v, a): the ideal-tracking case, no sensor noise in the loop.
    full = simulate(controller=ControllerParams(full_state=True), scenario=Scenario(duration_s=30.0, friction="off"))
    hgo = simulate(scenario=Scenario(duration_s=30.0, friction="off"))
    assert full.tracking_rms(5.0) < hgo.tracking_rms(5.0)


def test_disturbance_scenarios_force():
    t = np.linspace(0, 100, 1001)
    def par(sc):
        return parameter_vector(B, ControllerParams(), SensorParams(), sc)

    f_sine = [model.disturbance(x, par(Scenario(disturbance="sine"))) for x in t]
    assert max(f_sine) == pytest.approx(500.0, rel=1e-3)
    f_step = [model.disturbance(x, par(Scenario(disturbance="step"))) for x in t]
    assert f_step[0] == pytest.approx(0.0, abs=1e-6) and f_step[-1] == pytest.approx(800.0, rel=1e-6)
    assert model.disturbance(10.0, par(Scenario(disturbance="constant"))) == 500.0
    assert model.disturbance(10.0, par(Scenario(disturbance="none"))) == 0.0
