"""The overlapped update: behaviour log-probabilities, the decoupled PPO loss, the schedule."""

import csv
import json
import math

import numpy as np
import pytest
import torch
from torch import nn

from stoch2_policy.env import EnvConfig
from stoch2_policy.ppo import PPO, ActorCritic, PPOConfig
from stoch2_policy.runner import Runner, load_checkpoint, save_checkpoint, train
from stoch2_policy.train_config import TrainConfig
from stoch2_policy.workers import RolloutWorkers, actor_weights, gaussian_log_prob


def _tiny(**changes) -> TrainConfig:
    return TrainConfig(steps=3 * 2 * 64, envs=2, eval_every=0, seed=3,
                       ppo=PPOConfig(steps_per_env=64, epochs=1, minibatches=2), **changes)


def test_gaussian_log_prob_by_hand_and_against_torch():
    # one dimension, sigma = e^-1, a one sigma away from the mean:
    # -1/2 - ln(sigma) - ln(2 pi)/2 = -0.5 + 1 - 0.918939 = -0.418939
    got = gaussian_log_prob(np.array([[1.0 + math.exp(-1.0)]]), np.array([[1.0]]),
                            np.array([-1.0], dtype=np.float32))
    assert got[0] == pytest.approx(-0.5 + 1.0 - 0.5 * math.log(2 * math.pi), abs=1e-12)
    rng = np.random.default_rng(0)
    a, m = rng.normal(size=(7, 5)), rng.normal(size=(7, 5))
    log_std = rng.normal(size=5).astype(np.float32)
    want = torch.distributions.Normal(torch.as_tensor(m), torch.as_tensor(log_std).double().exp())
    assert np.allclose(gaussian_log_prob(a, m, log_std),
                       want.log_prob(torch.as_tensor(a)).sum(-1).numpy(), atol=1e-10)


def test_workers_record_the_log_probs_the_main_process_computes():
    torch.manual_seed(0)
    model = ActorCritic(34, 5)
    ppo = PPO(model, PPOConfig())
    workers = RolloutWorkers(EnvConfig(), 2, seed=1)
    try:
        workers.start_rollout(actor_weights(model), 40)
        assert workers.in_flight
        with pytest.raises(RuntimeError, match="in flight"):
            workers.start_rollout(actor_weights(model), 40)
        with pytest.raises(RuntimeError, match="in flight"):
            workers.check(actor_weights(model), 0.1, [1.0])
        results = workers.collect()
        assert not workers.in_flight
    finally:
        workers.close()
    for r in results:
        main = ppo.log_prob(r["obs"], r["actions"])
        assert r["behaviour_log_probs"].shape == (40,)
        assert np.allclose(r["behaviour_log_probs"], main, atol=1e-4)


def _batch(model, n=64, seed=0):
    rng = np.random.default_rng(seed)
    obs = rng.normal(size=(n, 34)).astype(np.float32)
    actions = rng.normal(size=(n, 5)).astype(np.float32)
    return {"obs": obs, "actions": actions, "advantages": rng.normal(size=n),
            "returns": rng.normal(size=n)}


def _update(batch, seed=0) -> tuple[dict, dict]:
    torch.manual_seed(seed)
    model = ActorCritic(34, 5)
    losses = PPO(model, PPOConfig(epochs=2, minibatches=2)).update(batch)
    return losses, {k: v.clone() for k, v in model.state_dict().items()}


def test_decoupled_loss_with_no_lag_is_ppo_and_weights_a_lagged_batch():
    torch.manual_seed(0)
    batch = _batch(ActorCritic(34, 5))
    torch.manual_seed(0)
    start = PPO(ActorCritic(34, 5), PPOConfig()).log_prob(batch["obs"], batch["actions"])
    plain_losses, plain = _update(batch)
    same_losses, same = _update({**batch, "log_probs": start, "behaviour_log_probs": start})
    assert all(torch.equal(plain[k], same[k]) for k in plain)  # weights exactly 1
    assert same_losses["lag_weight_mean"] == 1.0 and same_losses["lag_weight_capped"] == 0.0
    # the behaviour policy gave the first half of the samples e^1 more density: weight 1/e
    behaviour = start.copy()
    behaviour[:32] += 1.0
    lagged_losses, lagged = _update({**batch, "log_probs": start,
                                     "behaviour_log_probs": behaviour})
    assert lagged_losses["lag_weight_mean"] == pytest.approx((1 + math.exp(-1)) / 2, rel=1e-6)
    assert not all(torch.equal(plain[k], lagged[k]) for k in plain)
    # and a behaviour far less likely than the start is capped
    capped_losses, _ = _update({**batch, "log_probs": start,
                                "behaviour_log_probs": start - 5.0})
    assert capped_losses["lag_weight_capped"] == 1.0 and capped_losses["lag_weight_mean"] == 2.0


def test_overlapped_iterations_run_one_update_behind_and_a_check_collects_first(tmp_path):
    runner = Runner(_tiny(overlap=True), tmp_path)
    try:
        first = runner.iterate()  # on-policy: nothing was in flight
        assert "lag_weight_mean" not in first and runner.workers.in_flight
        runner.check()  # collects the rollout in flight, then checks the new weights
        assert not runner.workers.in_flight
        second = runner.iterate()  # the collected rollout ran on the weights before update 1
        assert second["lag_weight_mean"] == pytest.approx(1.0, abs=0.05)
        assert runner.workers.in_flight  # the third, during the second update
        runner.iterate()
        assert not runner.workers.in_flight  # the budget is met: nothing started
    finally:
        runner.close()


def test_overlapped_training_runs_to_its_budget_and_logs_the_lag(tmp_path):
    provenance = train(_tiny(overlap=True), tmp_path)
    assert provenance["env_steps"] == 3 * 2 * 64 and provenance["train_config"]["overlap"]
    with (tmp_path / "curve.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["lag_weight_mean"] == "" for r in rows] == [True, False, False]
    assert all(0.5 < float(r["lag_weight_mean"]) < 2.0 for r in rows[1:])


def test_overlap_on_one_worker_runs_it_in_a_process(tmp_path):
    runner = Runner(TrainConfig(steps=64, envs=1, eval_every=0, overlap=True,
                                ppo=PPOConfig(steps_per_env=64, epochs=1)), tmp_path)
    try:
        assert runner.workers._local is None and len(runner.workers._procs) == 1
    finally:
        runner.close()
    with pytest.raises(ValueError, match="overlap=True needs worker processes"):
        Runner(TrainConfig(envs=1, overlap=True), tmp_path / "b", in_process=True)


def test_checkpoint_from_before_the_setting_resumes_only_on_policy(tmp_path):
    config = _tiny()
    ppo = PPO(ActorCritic(34, 5), config.ppo)
    save_checkpoint(tmp_path / "checkpoint.pt", config, ppo, {"env_steps": 0, "update": 0,
                                                             "wall_s": 0.0})
    ckpt = torch.load(tmp_path / "checkpoint.pt", weights_only=True)
    saved = json.loads(ckpt["config"])
    del saved["overlap"]  # as a run saved before the setting existed
    ckpt["config"] = json.dumps(saved)
    torch.save(ckpt, tmp_path / "checkpoint.pt")
    load_checkpoint(tmp_path / "checkpoint.pt", config, ppo)  # overlap=False: the same
    with pytest.raises(ValueError, match=r"trained with overlap=False, this run has overlap=True"):
        load_checkpoint(tmp_path / "checkpoint.pt", _tiny(overlap=True), ppo)


def _reference_update(model, optimizer, batch, cfg, behaviour=None):
    """PPO's epochs written the plain way: minibatches from torch.randperm(n).chunk(), the
    Gaussian from torch.distributions with its checks, every field indexed per minibatch."""
    t = {k: torch.as_tensor(v, dtype=torch.float32) for k, v in batch.items()}
    weight = None
    if behaviour is not None:
        weight = torch.exp(torch.as_tensor(batch["log_probs"], dtype=torch.float64)
                           - torch.as_tensor(behaviour, dtype=torch.float64)).clamp(max=2.0)
        weight = weight.float()
    with torch.no_grad():
        obs = model.normalizer(t["obs"])
    adv = (t["advantages"] - t["advantages"].mean()) / (t["advantages"].std() + 1e-8)
    for _ in range(cfg.epochs):
        for idx in torch.randperm(obs.shape[0]).chunk(cfg.minibatches):
            dist = torch.distributions.Normal(model.actor(obs[idx]), model.log_std.exp())
            logp = dist.log_prob(t["actions"][idx]).sum(-1)
            ratio = torch.exp(logp - t["log_probs"][idx])
            a = adv[idx]
            surrogate = torch.min(ratio * a, ratio.clamp(1 - cfg.clip, 1 + cfg.clip) * a)
            if weight is not None:
                surrogate = weight[idx] * surrogate
            value_loss = (model.value(obs[idx]) - t["returns"][idx]).pow(2).mean()
            loss = (cfg.value_coef * value_loss - surrogate.mean()
                    - cfg.entropy_coef * dist.entropy().sum(-1).mean())
            optimizer.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(model.parameters(), cfg.max_grad_norm)
            optimizer.step()


@pytest.mark.parametrize("lagged", [False, True])
def test_update_equals_the_plain_ppo_loop_bit_for_bit(lagged):
    # 100 samples in 3 minibatches (34, 33, 33): the update's per-epoch shuffle and its
    # minibatch views must be the plain loop's minibatches, in the same order
    cfg = PPOConfig(epochs=2, minibatches=3, lr=1e-3, entropy_coef=0.01)
    torch.manual_seed(0)
    batch = _batch(ActorCritic(34, 5), n=100)
    rng = np.random.default_rng(1)
    batch["log_probs"] = rng.normal(size=100) - 3.0
    behaviour = batch["log_probs"] + 0.1 * rng.normal(size=100) if lagged else None
    models = []
    for plain in (True, False):
        torch.manual_seed(0)
        model = ActorCritic(34, 5)
        ppo = PPO(model, cfg)
        torch.manual_seed(7)
        for _ in range(2):
            if plain:
                _reference_update(model, ppo.optimizer, batch, cfg, behaviour)
                with torch.no_grad():
                    model.normalizer.update(torch.as_tensor(batch["obs"]))
            else:
                extra = {} if behaviour is None else {"behaviour_log_probs": behaviour}
                ppo.update({**batch, **extra})
        models.append(model.state_dict())
    assert all(torch.equal(models[0][k], models[1][k]) for k in models[0])
