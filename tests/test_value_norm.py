"""The critic's value normalisation (PopArt) and its Monte Carlo warm-up after a warm start."""

import numpy as np
import pytest
import torch

from stoch2_policy.ppo import PPO, ActorCritic, PPOConfig
from stoch2_policy.runner import Runner, train
from stoch2_policy.train_config import TrainConfig, apply_settings


def _values(model, obs):
    with torch.no_grad():
        return model.value(model.normalizer(obs)).numpy()


def test_without_value_norm_the_model_and_its_checkpoint_keys_are_as_before():
    keys = set(ActorCritic(34, 5).state_dict())
    assert not any(k.startswith("value_scale") for k in keys)
    assert {"value_scale.mean", "value_scale.var", "value_scale.count"} <= set(
        ActorCritic(34, 5, value_norm=True).state_dict())


def test_first_returns_set_the_scale_and_later_ones_keep_the_values():
    torch.manual_seed(0)
    model = ActorCritic(34, 5, value_norm=True)
    obs = torch.randn(200, 34)
    first = torch.tensor([100.0, 140.0, 160.0, 200.0])
    with torch.no_grad():
        model.rescale_value(first)
    # by hand: mean 150, population variance (50^2 + 10^2 + 10^2 + 50^2) / 4 = 1300
    # (the statistics start at a count of 1e-4, mean 0 and variance 1)
    assert float(model.value_scale.mean) == pytest.approx(150.0, rel=1e-5)
    assert float(model.value_scale.var) == pytest.approx(1300.0, rel=1e-4)
    raw = model.critic(model.normalizer(obs)).squeeze(-1).detach().numpy()
    assert np.allclose(_values(model, obs), raw * np.sqrt(1300.0) + 150.0, rtol=1e-4)
    before = _values(model, obs)
    with torch.no_grad():
        model.rescale_value(torch.tensor([20.0, 30.0, 40.0]))  # the scale moves ...
    assert float(model.value_scale.mean) != pytest.approx(150.0, rel=1e-3)
    assert np.allclose(_values(model, obs), before, rtol=1e-5, atol=1e-3)  # ... values do not


def _fit(value_norm: bool, updates: int) -> float:
    """RMS error in return units of a new critic fitted to returns near 150 (as a warm
    start's are: 0.8 a step over a 200-step horizon) for `updates` critic-only updates."""
    torch.manual_seed(1)
    rng = np.random.default_rng(1)
    obs = rng.normal(size=(512, 34)).astype(np.float32)
    returns = (150.0 + 15.0 * obs[:, 0]).astype(np.float32)
    batch = {"obs": obs, "actions": rng.normal(size=(512, 5)).astype(np.float32),
             "advantages": rng.normal(size=512).astype(np.float32), "returns": returns}
    ppo = PPO(ActorCritic(34, 5, value_norm=value_norm), PPOConfig(lr=1e-4))
    for _ in range(updates):
        ppo.update(batch, critic_only=True)
    return float(np.sqrt(np.mean((ppo.value(obs) - returns) ** 2)))


def test_value_norm_fits_a_new_critic_in_a_few_updates_where_raw_returns_take_hundreds():
    raw, normed = _fit(False, 10), _fit(True, 10)
    assert raw > 100.0  # the raw critic has moved a few units towards 150
    assert normed < 15.0  # below the spread of the returns themselves: it fits more than the mean


def _tiny(tmp_path, **changes):
    cfg = TrainConfig(steps=256, envs=1, eval_every=0, check_seconds=1.0, seed=7,
                      ppo=PPOConfig(steps_per_env=128, epochs=1, minibatches=2))
    return apply_settings(cfg, {"spine": "rigid", "init_from": "rigid", **changes})


def test_monte_carlo_warm_up_uses_lambda_one_then_the_run_s_own(tmp_path, monkeypatch):
    from stoch2_policy import storage

    lambdas = []
    real = storage.RolloutStorage.batch

    def spy(self, value, gamma, lam):
        lambdas.append(lam)
        return real(self, value, gamma, lam)

    monkeypatch.setattr(storage.RolloutStorage, "batch", spy)
    config = _tiny(tmp_path, steps=384, critic_warmup=2, critic_warmup_mc=True,
                   **{"ppo.value_norm": True})
    train(config, tmp_path)
    assert lambdas == [1.0, 1.0, config.ppo.gae_lambda]
    lambdas.clear()
    train(_tiny(tmp_path / "b", steps=384, critic_warmup=2), tmp_path / "b")
    assert lambdas == [config.ppo.gae_lambda] * 3  # without the flag, as every run before


def test_a_value_norm_run_resumes_with_its_scale_and_an_older_checkpoint_still_loads(tmp_path):
    config = _tiny(tmp_path, critic_warmup=1, critic_warmup_mc=True, **{"ppo.value_norm": True})
    train(config, tmp_path / "new")
    saved = torch.load(tmp_path / "new" / "checkpoint.pt", weights_only=True)["model"]
    assert float(saved["value_scale.count"]) > 1.0
    resumed = Runner(apply_settings(config, {"steps": 512}), tmp_path / "new", resume=True)
    try:
        assert torch.equal(resumed.model.value_scale.mean, saved["value_scale.mean"])
    finally:
        resumed.workers.close()
    # a run saved before these settings existed reads them as off
    old = _tiny(tmp_path)
    train(old, tmp_path / "old")
    ckpt = torch.load(tmp_path / "old" / "checkpoint.pt", weights_only=True)
    import json

    settings = json.loads(ckpt["config"])
    settings.pop("critic_warmup_mc")
    settings["ppo"].pop("value_norm")
    ckpt["config"] = json.dumps(settings)
    torch.save(ckpt, tmp_path / "old" / "checkpoint.pt")
    again = Runner(apply_settings(old, {"steps": 512}), tmp_path / "old", resume=True)
    try:
        assert again.model.value_scale is None and again.progress["env_steps"] == 256
    finally:
        again.workers.close()


def test_returns_to_go_by_hand():
    from stoch2_policy.critic_check import returns_to_go

    # gamma 0.5: G2 = 4, G1 = 2 + 0.5 * 4 = 4, G0 = 1 + 0.5 * 4 = 3
    assert returns_to_go(np.array([1.0, 2.0, 4.0]), 0.5).tolist() == [3.0, 4.0, 4.0]


def test_critic_check_compares_a_run_s_critic_with_its_returns(tmp_path):
    from stoch2_policy.critic_check import critic_check, main

    config = _tiny(tmp_path, critic_warmup=1, critic_warmup_mc=True, **{"ppo.value_norm": True})
    train(config, tmp_path)
    got = critic_check(tmp_path, steps=60, tail=20)
    assert got["steps"] <= 60 and 0 < got["compared"] <= got["steps"]
    assert got["compared"] == (got["steps"] if got["fell"] else got["steps"] - 20)
    assert all(np.isfinite(got[k]) for k in ("return_mean", "value_mean", "rms_error"))
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "checkpoint.pt").write_bytes(b"not a checkpoint")
    assert main([str(tmp_path / "bad")]) == 2
    with pytest.raises(ValueError, match="bad/checkpoint.pt"):
        critic_check(tmp_path / "bad")
