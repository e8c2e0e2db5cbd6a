"""Controllers in the 5-D action space, behind one interface the env, node and CLI share.

A controller maps (observation, time) to a physical action; `command` then turns the
action into joint targets through the one action -> IK implementation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from stoch2_policy.action import JointTargets, joint_targets
from stoch2_policy.gait import BoundGait
from stoch2_sim.config import is_real

RELEASED_POLICIES = {"spine": "spine.pt", "rigid": "rigid.pt",
                     "spine_cmd": "spine_cmd.pt", "rigid_cmd": "rigid_cmd.pt",
                     "spine_rhythm": "spine_rhythm.pt", "rigid_rhythm": "rigid_rhythm.pt",
                     "spine_lateral": "spine_lateral.pt", "rigid_lateral": "rigid_lateral.pt",
                     "spine16_lateral": "spine16_lateral.pt",
                     "spine_lateral_v1.5": "spine_lateral_v1.5.pt",
                     "rigid_lateral_v1.5": "rigid_lateral_v1.5.pt"}
"""Names of the study's released policies in stoch2_policy/policies/ (to run the robot over
0.5-2.5 m/s, use RELEASED_SCHEDULES; study_policy_note): fixed-speed (2.0 m/s) ones,
speed-conditioned ones (`_cmd`, the target speed is an input) and fixed-speed ones that
set the bound's rhythm themselves (`_rhythm`, prior "rhythm"), and the headline's seed 0
of each setting: the learned rhythm with the lateral stabiliser (`_lateral`, 2.0 m/s, or
`_lateral_v1.5`; `spine16_` has 16 N m spine motors; docs/study/README.md)."""


class Controller(Protocol):
    """What every controller offers."""

    name: str

    def reset(self) -> None:
        """Forget any internal state (a rhythm policy's phase) before an episode."""

    def act(self, observation: np.ndarray, time_s: float) -> np.ndarray:
        """Physical 5-D action for this control step."""

    def set_command(self, v_des: float) -> None:
        """Commanded forward speed [m/s] (ignored by controllers that run one speed)."""


@dataclass
class ScriptedBound:
    """The open-loop scripted bound (ignores the observation)."""

    gait: BoundGait = field(default_factory=BoundGait)
    name: str = "scripted"

    def reset(self) -> None:
        """Nothing to reset: the gait is a function of time."""

    def act(self, observation: np.ndarray, time_s: float) -> np.ndarray:
        """The gait's action at `time_s`."""
        return self.gait.action(time_s)

    def set_command(self, v_des: float) -> None:
        """The scripted gait runs one speed: the command is ignored."""


_GAIT = BoundGait()
STAND_ACTION = (_GAIT.stance_r_m, _GAIT.alpha_offset_rad, _GAIT.stance_r_m, _GAIT.alpha_offset_rad,
                0.0)
"""The standing pose (r, alpha, r, alpha, beta): every foot at the bound's stance length under
the centre of its sweep, the spine straight."""


def check_stand(value: float, name: str = "stand_s") -> float:
    """Return `value` if it is a finite number >= 0 [s], else raise ValueError naming `name`."""
    if not (is_real(value) and value >= 0):
        raise ValueError(f"{name} must be a finite number >= 0 [s], got {value!r}")
    return value


@dataclass
class StandFirst:
    """A controller that holds STAND_ACTION until `stand_s` of the run's time, then hands
    over to `inner`: a robot that stands before it bounds, as one put down on its feet
    does, instead of starting its gait in the air.

    The inner controller is reset with this one and first acts at the handover, its clock
    starting there (time_s - stand_s), so its phase and stabiliser state begin at the
    first step it controls. For `blend_s` after the handover the 5-D action crossfades
    linearly from STAND_ACTION to the inner controller's (its weight t / blend_s, t from
    the handover; anything the inner controller adds after the 5-D action, such as the
    lateral stabiliser's offsets, passes unblended): the released policies, trained from
    the study's start only, fall within half a second when handed a standing robot at
    once, and a one-second crossfade carries them into their gait (docs/study/README.md,
    "A standing start"). The time is the observation's (the run's clock), so the node graph
    and an in-process run hand over on the same step."""

    inner: Controller
    stand_s: float
    blend_s: float = 1.0

    def __post_init__(self):
        check_stand(self.stand_s)
        check_stand(self.blend_s, "blend_s")
        self.name = (f"{self.inner.name} (standing {self.stand_s:g} s first, "
                     f"{self.blend_s:g} s crossfade)")

    def reset(self) -> None:
        """Reset the inner controller; stand again from the run's start."""
        self.inner.reset()

    def act(self, observation: np.ndarray, time_s: float) -> np.ndarray:
        """STAND_ACTION before `stand_s`, then the inner controller's action, crossfaded
        in from STAND_ACTION over `blend_s`."""
        if time_s < self.stand_s - 1e-9:
            return np.array(STAND_ACTION)
        t = time_s - self.stand_s
        action = self.inner.act(observation, t)
        if t < self.blend_s:
            w = max(t, 0.0) / self.blend_s
            action = np.array(action, dtype=float)
            action[:5] = (1.0 - w) * np.array(STAND_ACTION) + w * action[:5]
        return action

    def set_command(self, v_des: float) -> None:
        """Passed on to the inner controller."""
        self.inner.set_command(v_des)

    def __getattr__(self, name: str):
        """Everything else (metadata, prior, ...) is the inner controller's."""
        if name == "inner":  # not yet set (copy, unpickling): no recursion
            raise AttributeError(name)
        return getattr(self.inner, name)


def command(controller: Controller, observation: np.ndarray, time_s: float,
            spine_mode: str) -> JointTargets:
    """One control step: controller action -> joint targets."""
    return joint_targets(controller.act(observation, time_s), spine_mode)


SCHEDULE_SUFFIX = ".schedule.json"  # schedule.SUFFIX, without importing torch here
RELEASED_SCHEDULES = {"spine_speeds": "spine_speeds.schedule.json",
                      "rigid_speeds": "rigid_speeds.schedule.json"}
"""Speed schedules in stoch2_policy/policies/ (schedule.py): each model's fixed-speed
lateral policies (7 N m spine motors for the spine, each entry the best of its training
seeds on held-out 60 s runs, docs/study/README.md) behind one controller; the command
picks the policy. Entries at 0.5-2.5 m/s: the rigid one's 2.0 m/s entry and the spine
one's 1.5 m/s entry are interpolated between their neighbours, and the spine one runs
slower commands on its slowest entry (the files say which)."""


def study_policy_note(name: str) -> str | None:
    """What the policy node warns of when started with one of RELEASED_POLICIES (None for a
    speed schedule, the scripted bound or a file path): those are the study's policies, each
    trained for one setting, and are not held to the schedules' standard of 60 s without a
    fall at every speed."""
    if name not in RELEASED_POLICIES:
        return None
    return (f"{name} is one of the study's policies, trained for one setting; it is not held "
            f"to the speed schedules' 60 s no-fall standard and may fall in long runs. To run "
            f"the robot use {' or '.join(RELEASED_SCHEDULES)} (docs/study/README.md, 'Bounds "
            f"that last').")


def policy_path(name: str) -> Path:
    """File of a released policy or schedule name, or `name` itself taken as a path."""
    folder = Path(__file__).resolve().parent / "policies"
    if name in RELEASED_POLICIES:
        return folder / RELEASED_POLICIES[name]
    if name in RELEASED_SCHEDULES:
        return folder / RELEASED_SCHEDULES[name]
    return Path(name)


def make_controller(name: str, v_des: float | None = None, stand_s: float = 0.0,
                    stand_blend_s: float = 1.0) -> Controller:
    """'scripted', a released policy or schedule name (RELEASED_POLICIES,
    RELEASED_SCHEDULES), a policy file path or a schedule file path (`*.schedule.json`).

    v_des: the commanded speed [m/s] for a speed-conditioned policy (ValueError outside
    its trained range); None keeps the speed its file records.
    stand_s: > 0 wraps it in StandFirst (stand that long before the gait starts, then
    crossfade into it over stand_blend_s)."""
    if name == "scripted":
        controller: Controller = ScriptedBound()
    elif str(policy_path(name)).endswith(SCHEDULE_SUFFIX):
        from stoch2_policy.schedule import read_schedule  # torch only when needed

        controller = read_schedule(policy_path(name))
    else:
        from stoch2_policy.policy_file import load_policy  # torch only when needed

        controller = load_policy(policy_path(name))
    if v_des is not None:
        controller.set_command(v_des)
    return StandFirst(controller, stand_s, stand_blend_s) if stand_s else controller
