"""Shared test set-up: DDS stays on this machine, on a domain of the tests' own."""

import os

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# A run takes a domain from its pid (so that two runs on one machine rarely meet); under
# pytest-xdist from the controller's pid, and each worker 5 domains further on (a test
# may run several graphs at once on the next domains).
_worker = os.environ.get("PYTEST_XDIST_WORKER", "")
if _worker.startswith("gw"):
    os.environ["ROS_DOMAIN_ID"] = str(100 + (os.getppid() + 5 * int(_worker[2:])) % 100)
else:
    os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))


@pytest.fixture(scope="session")
def rhythm_policy(tmp_path_factory):
    """A rhythm policy file (36 inputs, 7 outputs) exported from a seeded random ActorCritic:
    small residuals, and a frequency output that varies with the observation (about
    4-7 Hz over the first 3 s of the bound, no fall)."""
    from dataclasses import asdict

    import torch

    from stoch2_policy.env import EnvConfig
    from stoch2_policy.policy_file import export_policy
    from stoch2_policy.ppo import ActorCritic

    torch.manual_seed(11)
    model = ActorCritic(36, 7)
    with torch.no_grad():
        model.actor[-2].weight.normal_(0.0, 0.1)
        model.actor[-2].weight[5].normal_(0.0, 0.5)  # the frequency output
    path = tmp_path_factory.mktemp("rhythm") / "rhythm.pt"
    export_policy(model, path, {"spine": "active", "v_des": 2.0,
                                "env_config": asdict(EnvConfig(prior="rhythm"))})
    return path


# The slowest files first, so that under pytest-xdist their long tests start at once and
# the quick ones fill in around them (longest first; the rest keep their order).
SLOW_FIRST = ("test_sweep.py", "test_realtime.py", "test_learning.py", "test_analyze.py",
              "test_graph.py", "test_policy_files.py")


def pytest_collection_modifyitems(items):
    def rank(item):
        name = item.path.name
        return SLOW_FIRST.index(name) if name in SLOW_FIRST else len(SLOW_FIRST)

    items.sort(key=rank)
