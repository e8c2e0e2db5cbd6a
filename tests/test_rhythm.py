"""The rhythm generator: phase stepping, its observation, output maps, the env prior "rhythm"."""

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from stoch2_policy import action as A
from stoch2_policy.env import EnvConfig, Stoch2BoundEnv
from stoch2_policy.gait import BoundGait
from stoch2_policy.prior import GENERATOR_KIND, Prior
from stoch2_policy.rhythm import RhythmConfig, RhythmGenerator, geometric
from stoch2_sim import robot as R

DT = 0.01  # [s] control period


def test_frequency_and_stride_maps_at_minus_one_zero_plus_one():
    c = RhythmConfig()
    # 2.7 * 4 ** ((u + 1) / 2): u = -1 -> 2.7;  0 -> 2.7 * 2 = 5.4;  +1 -> 2.7 * 4 = 10.8
    assert [c.frequency_hz(u) for u in (-1.0, 0.0, 1.0)] == pytest.approx([2.7, 5.4, 10.8])
    # u = 0.5 -> 2.7 * 4 ** 0.75 = 2.7 * 2.828427 = 7.636753
    assert c.frequency_hz(0.5) == pytest.approx(7.636753, abs=1e-6)
    # 0.5 * 4 ** ((u + 1) / 2): 0.5, 1.0, 2.0
    assert [c.stride_scale(u) for u in (-1.0, 0.0, 1.0)] == pytest.approx([0.5, 1.0, 2.0])
    assert c.frequency_hz(3.0) == pytest.approx(10.8)  # outside [-1, 1]: clipped
    assert geometric(-7.0, 1.0, 9.0) == pytest.approx(1.0)


def test_phase_steps_by_two_pi_f_dt_and_wraps():
    gen = RhythmGenerator(RhythmConfig(control_dt_s=DT))
    gen.advance(5.0)  # 2 pi * 5 Hz * 0.01 s = 0.1 pi
    assert gen.phase_rad == pytest.approx(0.1 * math.pi)
    for _ in range(24):
        gen.advance(5.0)
    # 25 steps: 2.5 pi -> wrapped to 0.5 pi
    assert gen.phase_rad == pytest.approx(0.5 * math.pi)
    assert 0.0 <= gen.phase_rad < 2.0 * math.pi
    gen.advance(2.5)  # + 2 pi * 2.5 * 0.01 = 0.05 pi -> 0.55 pi
    assert gen.phase_rad == pytest.approx(0.55 * math.pi)


def test_observation_is_sin_and_cos_of_the_phase_and_reset_restarts_it():
    gen = RhythmGenerator(RhythmConfig(control_dt_s=DT))
    assert gen.observation() == pytest.approx([0.0, 1.0])  # phi = 0
    for _ in range(5):
        gen.advance(5.0)  # 5 * 0.1 pi = pi / 2
    assert gen.observation() == pytest.approx([1.0, 0.0], abs=1e-7)
    for _ in range(10):
        gen.advance(5.0)  # 1.5 pi: sin -1, cos 0
    assert gen.observation() == pytest.approx([-1.0, 0.0], abs=1e-7)
    assert gen.observation().dtype == np.float32
    gen.reset()
    assert gen.phase_rad == 0.0 and gen.observation() == pytest.approx([0.0, 1.0])


def test_at_the_scripted_frequency_the_generator_is_the_scripted_bound():
    gait = BoundGait()
    gen = RhythmGenerator(RhythmConfig(control_dt_s=DT), gait)
    for k in range(300):  # 3 s: 16 cycles, the phase wrapped each time
        assert np.abs(gen.action() - gait.action(k * DT)).max() < 1e-9
        gen.advance(gait.frequency_hz)


def test_stride_scale_multiplies_the_alpha_sweep_only():
    gen = RhythmGenerator(RhythmConfig(control_dt_s=DT))
    # phase 0 = front touchdown: alpha = offset + sweep = -0.123 + 0.174 = 0.051
    # with stride 2: -0.123 + 0.348 = 0.225; r stays 0.197 (stance radius)
    base, wide = gen.action(1.0), gen.action(2.0)
    assert base[1] == pytest.approx(0.051) and wide[1] == pytest.approx(0.225)
    assert wide[0] == pytest.approx(0.197) and wide[0] == base[0] and wide[4] == base[4]


def test_bad_ranges_are_named():
    with pytest.raises(ValueError, match="frequency_min_hz"):
        RhythmConfig(frequency_min_hz=0.0)
    with pytest.raises(ValueError, match="stride_min"):
        RhythmConfig(stride_min=3.0, stride_max=2.0)
    with pytest.raises(ValueError, match="control_dt_s"):
        RhythmConfig(control_dt_s=-0.01)


def test_prior_step_order_action_at_phi_t_then_frequency_sets_phi_t_plus_1():
    prior = Prior("rhythm", 0.5, BoundGait(), RhythmConfig(control_dt_s=DT))
    gen = RhythmGenerator(RhythmConfig(control_dt_s=DT))
    out = np.zeros(7)
    out[5] = -1.0  # 2.7 Hz: the next phase is 2 pi * 2.7 * 0.01 = 0.054 pi
    first = prior.action(out, 0.0)
    assert np.abs(first - gen.action()).max() < 1e-12  # zero residual, stride 1: phi_0 = 0
    assert prior.frequency_hz == pytest.approx(2.7)
    assert prior.rhythm.phase_rad == pytest.approx(0.054 * math.pi)
    out[:5] = 1.0  # full residual: +0.5 of the box on every entry, clipped to the box
    second = prior.action(out, 0.01)
    gen.advance(2.7)
    want = A.to_physical(A.to_normalised(gen.action()) + 0.5)
    assert np.abs(second - want).max() < 1e-12
    prior.reset()
    assert prior.rhythm.phase_rad == 0.0


@pytest.mark.parametrize("bad", [np.zeros(5), np.full(7, np.nan)])
def test_prior_refuses_a_wrong_output_and_keeps_its_phase(bad):
    prior = Prior("rhythm")
    with pytest.raises(ValueError, match="policy output"):
        prior.action(bad, 0.0)
    assert prior.rhythm.phase_rad == 0.0


def test_prior_metadata_round_trips_and_bad_fields_are_named():
    prior = Prior("rhythm", 0.3, BoundGait(), RhythmConfig(frequency_max_hz=9.0))
    meta = prior.metadata()
    assert meta["generator"]["kind"] == GENERATOR_KIND and meta["residual_scale"] == 0.3
    again = Prior.from_metadata(meta)
    assert again.rhythm.config == prior.rhythm.config and again.gait == prior.gait
    cases = [({"prior": "cpg"}, "prior is 'cpg'"),
             ({"generator": {**meta["generator"], "kind": "hopf"}}, "generator.kind is 'hopf'"),
             ({"generator": {**meta["generator"], "phase_lag": 1}}, "generator.phase_lag"),
             ({"gait": {**meta["gait"], "wiggle": 1}}, "gait.wiggle"),
             ({"residual_scale": None}, "residual_scale is None"),
             ({"gait": None}, "gait is None"),
             ({"generator": {**meta["generator"], "frequency_min_hz": -1}}, "frequency_min_hz")]
    for change, message in cases:
        with pytest.raises(ValueError, match=message):
            Prior.from_metadata({**meta, **change})
    missing = {k: v for k, v in meta["generator"].items() if k != "stride_max"}
    with pytest.raises(ValueError, match="generator.stride_max is missing"):
        Prior.from_metadata({**meta, "generator": missing})


def test_env_config_layouts():
    plain, rhythm = EnvConfig(prior="none"), EnvConfig(prior="rhythm", speed_command=True)
    assert (plain.obs_dim, plain.action_dim) == (34, 5)  # the study's method
    assert (rhythm.obs_dim, rhythm.action_dim) == (37, 7)
    assert rhythm.obs_names[33:] == ("quat.w", "phase.sin", "phase.cos", "cmd.v_des")
    assert rhythm.action_names[5:] == ("rhythm.frequency_hz", "rhythm.stride_scale")
    env = Stoch2BoundEnv(prior="none")
    assert env.observation_space.shape == (34,) and env.action_space.shape == (5,)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (34,)
    env.close()
    with pytest.raises(ValueError, match="prior must be one of"):
        EnvConfig(prior="cpg")


def _dominant_hz(signal: np.ndarray, dt: float = DT) -> float:
    """Peak of the zero-padded, windowed spectrum of a signal."""
    x = (signal - signal.mean()) * np.hanning(len(signal))
    spectrum = np.abs(np.fft.rfft(x, 1 << 14))
    return float(np.fft.rfftfreq(1 << 14, dt)[np.argmax(spectrum)])


def test_env_rhythm_smoke_and_checker():
    env = Stoch2BoundEnv(prior="rhythm")
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (36,) and env.action_space.shape == (7,)
    assert obs[34:] == pytest.approx([0.0, 1.0])
    for _ in range(20):
        obs, reward, _, _, info = env.step(env.action_space.sample())
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert 2.7 - 1e-9 <= info["frequency_hz"] <= 10.8 + 1e-9
    obs, _ = env.reset(seed=0)
    assert obs[34:] == pytest.approx([0.0, 1.0])  # reset restarts the phase
    env.close()


@pytest.mark.parametrize("u, hz", [(-1.0, 2.7), (1.0, 10.8)])
def test_constant_frequency_output_sets_the_measured_stride_frequency(u, hz):
    env = Stoch2BoundEnv(prior="rhythm")
    obs, _ = env.reset(seed=1)
    action = np.zeros(7, dtype=np.float32)
    action[5] = u  # -1: half the scripted 5.4 Hz, +1: twice it
    hips = []
    for k in range(1, 301):
        obs, *_ = env.step(action)
        phase = 2 * math.pi * hz * DT * k  # the observation carries phi_k
        assert obs[34:] == pytest.approx([math.sin(phase), math.cos(phase)], abs=1e-5)
        hips.append(obs[R.HIP_INDEX["fl"]])  # the measured front-left hip angle [rad]
    env.close()
    assert _dominant_hz(np.array(hips[50:])) == pytest.approx(hz, abs=0.15)
