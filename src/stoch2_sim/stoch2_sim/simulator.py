"""Joint-level Stoch 2 simulator core: what the robot's motor drivers expose, in PyBullet.

Each control step takes position targets (and optional velocity targets) for the 10
actuated joints, runs a PD loop with a torque limit at every physics substep, and
returns measured joint positions, velocities, the torques actually applied, the IMU,
ground-truth base pose and twist, and foot contacts. No rclpy here.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from pathlib import Path

import numpy as np
import pybullet
from pybullet_utils import bullet_client

from stoch2_sim import robot as R
from stoch2_sim.config import SimConfig, SimState, SpineMode, stamp_seconds, validate_targets
from stoch2_sim.description import closure_pivots, urdf_path

__all__ = ["SimConfig", "SimState", "SpineMode", "Simulator", "stamp_seconds",
           "validate_targets"]

@contextlib.contextmanager
def _c_stdout_to_stderr():
    """Send what PyBullet's C code prints to stdout to stderr (keeps --json output clean)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


class _CachedClient:
    """A BulletClient whose bound functions are looked up once: BulletClient.__getattr__
    builds a new functools.partial on every call (1-2 us, some 20 times a control step);
    here the first lookup of a name stores it on the instance."""

    def __init__(self, client):
        self._client = client

    def __getattr__(self, name):
        value = getattr(self._client, name)
        if name != "disconnect":  # nothing may use a cached call after it
            setattr(self, name, value)
        return value


PUSH_STREAM = 0x5055534
"""Second key of the pushes' random stream: the start pose draws from the seed alone, so
switching pushes on leaves every start as it was."""


def _push_rng(seed: int) -> np.random.Generator:
    return np.random.default_rng([int(seed), PUSH_STREAM])


class Simulator:
    """PyBullet Stoch 2 with closed five-bar legs and a PD motor loop at physics rate."""

    def __init__(self, config: SimConfig = SimConfig(), client=None):
        self.config = config
        self._owns_client = client is None
        if client is None:
            mode = pybullet.GUI if config.gui else pybullet.DIRECT
            with _c_stdout_to_stderr():
                client = bullet_client.BulletClient(connection_mode=mode)
        self.p = _CachedClient(client)
        self.clamp_count = 0
        self._rng = np.random.default_rng(config.seed)
        self._push_rng = _push_rng(config.seed)
        self.pushes: list[tuple[float, float, float]] = []
        """(time [s], dvx, dvy [m/s], world frame) of every push since the last reset."""
        self._load()
        self.reset()

    # --- set-up -------------------------------------------------------------------
    def _load(self) -> None:
        path = Path(self.config.urdf) if self.config.urdf else urdf_path()
        if not path.is_file():
            raise FileNotFoundError(f"robot URDF not found: {path}")
        p = self.p
        p.resetSimulation()
        p.setGravity(0, 0, -R.GRAVITY_MPS2)
        p.setPhysicsEngineParameter(fixedTimeStep=self.config.physics_dt_s,
                                    numSolverIterations=self.config.solver_iterations,
                                    erp=self.config.erp, contactERP=self.config.erp,
                                    deterministicOverlappingPairs=1)
        self.plane = p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE))
        try:
            with _c_stdout_to_stderr():
                self.body = p.loadURDF(str(path), [0, 0, self.config.start_height_m],
                                       flags=p.URDF_USE_INERTIA_FROM_FILE)
        except pybullet.error as exc:
            raise ValueError(f"cannot load robot URDF {path}: {exc}") from exc
        self.joint_index = {p.getJointInfo(self.body, i)[1].decode(): i
                            for i in range(p.getNumJoints(self.body))}
        missing = [n for n in R.MOTOR_JOINTS if n not in self.joint_index]
        if missing:
            raise ValueError(f"URDF {path} lacks joints {missing}")
        self.motor_ids = [self.joint_index[n] for n in R.MOTOR_JOINTS]
        self.foot_ids = [self.joint_index[f"{leg}_foot_joint"] for leg in R.LEGS]
        self._foot_slot = {link: k for k, link in enumerate(self.foot_ids)}
        self._spine_ids = [self.joint_index[n] for n in R.SPINE_JOINTS]
        self._pd_slots = (list(range(R.NUM_MOTORS)) if self.config.spine_mode == "active"
                          else [i for i in range(R.NUM_MOTORS) if i not in R.SPINE_INDEX])
        self._pd_ids = [self.motor_ids[i] for i in self._pd_slots]
        self._add_closures()
        self._hip_in_abduction = {
            leg: np.array(p.getJointInfo(self.body, self.joint_index[f"{leg}_hip_joint"])[14])
            for leg in R.LEGS}
        for link in self.foot_ids:
            p.changeDynamics(self.body, link, lateralFriction=self.config.friction)
        p.changeDynamics(self.plane, -1, lateralFriction=self.config.plane_friction)
        cfg = self.config
        gains = np.where([n in R.SPINE_JOINTS for n in R.MOTOR_JOINTS], 1.0, 0.0)
        self._kp = (cfg.spine_kp * gains + cfg.kp * (1 - gains))[self._pd_slots]
        self._kd = (cfg.spine_kd * gains + cfg.kd * (1 - gains))[self._pd_slots]
        limit = cfg.spine_torque_limit_nm * gains + cfg.torque_limit_nm * (1 - gains)
        self._limit = limit[self._pd_slots]
        self._neg_limit = -self._limit

    def _add_closures(self) -> None:
        p = self.p
        pivots = closure_pivots()
        self._closure_links = []
        for leg in R.LEGS:
            hip = self.joint_index[f"{leg}_lower_hip_joint"]
            knee = self.joint_index[f"{leg}_lower_knee_joint"]
            com_hip = np.array(p.getDynamicsInfo(self.body, hip)[3])
            com_knee = np.array(p.getDynamicsInfo(self.body, knee)[3])
            cid = p.createConstraint(self.body, hip, self.body, knee, p.JOINT_POINT2POINT,
                                     [0, 0, 0], pivots["lower_hip"] - com_hip,
                                     pivots["lower_knee"] - com_knee)
            p.changeConstraint(cid, maxForce=self.config.closure_max_force_n)
            self._closure_links.append((hip, knee))

    def reset(self, seed: int | None = None) -> SimState:
        """Put the robot at its zero pose (legs closed) above the ground, at rest."""
        p = self.p
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            self._push_rng = _push_rng(seed)
        pitch = self._rng.uniform(-1, 1) * self.config.start_noise_rad
        quat = p.getQuaternionFromEuler([0, pitch, 0])
        p.resetBasePositionAndOrientation(self.body, [0, 0, self.config.start_height_m], quat)
        p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0])
        for j in range(p.getNumJoints(self.body)):
            p.resetJointState(self.body, j, 0.0, 0.0)
        all_ids = list(range(p.getNumJoints(self.body)))
        p.setJointMotorControlArray(self.body, all_ids, p.VELOCITY_CONTROL,
                                    forces=[0.0] * len(all_ids))
        if self.config.spine_mode == "rigid":
            p.setJointMotorControlArray(self.body, self._spine_ids, p.POSITION_CONTROL,
                                        targetPositions=[0.0, 0.0],
                                        forces=[self.config.rigid_spine_hold_nm] * 2)
        self.steps = 0
        self.time_s = 0.0
        self.pushes = []
        self._next_push_s = self._push_interval() if self.config.pushes else math.inf
        self._effort = np.zeros(R.NUM_MOTORS)
        self._prev_lin_vel = np.zeros(3)
        self._hold = np.zeros(R.NUM_MOTORS)
        self.state = self._measure(0.0, 0.0, 0)
        return self.state

    # --- the control step ---------------------------------------------------------
    def step(self, position_targets, velocity_targets=None) -> SimState:
        """Advance one control period towards the targets; returns the new state."""
        q_target = validate_targets("position_targets", position_targets)
        dq_target = (np.zeros(R.NUM_MOTORS) if velocity_targets is None
                     else validate_targets("velocity_targets", velocity_targets))
        clipped = np.clip(q_target, R.MOTOR_LOWER_RAD, R.MOTOR_UPPER_RAD)
        n_clamped = int(np.count_nonzero(clipped != q_target))
        self.clamp_count += n_clamped
        q_t = clipped[self._pd_slots]
        dq_t = dq_target[self._pd_slots]
        p, body, ids, torque_ctrl = self.p, self.body, self._pd_ids, self.p.TORQUE_CONTROL
        kp, kd = self._kp, self._kd
        limit, dt = self._limit, self.config.physics_dt_s
        energy = work = 0.0
        tau = np.zeros(len(ids))
        if self.time_s >= self._next_push_s:
            self._push()
        # the ufuncs themselves (np.clip's and .sum()'s wrappers cost more than their
        # arithmetic on 10 values, 5 times a step): the same values, bit for bit
        low, add, maximum, minimum = self._neg_limit, np.add.reduce, np.maximum, np.minimum
        for _ in range(self.config.substeps):
            q, dq = np.array([s[:2] for s in p.getJointStates(body, ids)]).T
            tau = minimum(maximum(kp * (q_t - q) + kd * (dq_t - dq), low), limit)
            p.setJointMotorControlArray(body, ids, torque_ctrl, forces=tau)
            p.stepSimulation()
            power = tau * dq
            energy += float(add(np.abs(power))) * dt
            work += float(add(maximum(power, 0.0))) * dt
        self._effort[self._pd_slots] = tau
        self.steps += 1
        self.time_s = stamp_seconds(self.steps * self.config.control_dt_ns)
        self.state = self._measure(energy, work, n_clamped)
        return self.state

    def _push_interval(self) -> float:
        """Time to the next push: uniform in [0.5, 1.5] x push_interval_s."""
        return self.config.push_interval_s * float(self._push_rng.uniform(0.5, 1.5))

    def _push(self) -> None:
        """Change the body's horizontal velocity by push_speed_mps in a random heading, as a
        shove would (the legs move with the body; the IMU reads the jump as an acceleration)."""
        heading = float(self._push_rng.uniform(0.0, 2.0 * math.pi))
        dv = self.config.push_speed_mps * np.array([math.cos(heading), math.sin(heading), 0.0])
        lin, ang = self.p.getBaseVelocity(self.body)
        self.p.resetBaseVelocity(self.body, list(np.array(lin) + dv), list(ang))
        self.pushes.append((self.time_s, float(dv[0]), float(dv[1])))
        self._next_push_s = self.time_s + self._push_interval()

    def _measure(self, energy: float, work: float, n_clamped: int) -> SimState:
        p = self.p
        js = p.getJointStates(self.body, self.motor_ids)
        position = np.array([s[0] for s in js])
        velocity = np.array([s[1] for s in js])
        effort = self._effort.copy()
        if self.config.spine_mode == "rigid":
            effort[list(R.SPINE_INDEX)] = [js[i][3] for i in R.SPINE_INDEX]
        pos, quat = p.getBasePositionAndOrientation(self.body)
        lin, ang = p.getBaseVelocity(self.body)
        rot = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        lin, ang = np.array(lin), np.array(ang)
        accel_world = (lin - self._prev_lin_vel) / self.config.control_dt_s
        accel_world[2] += R.GRAVITY_MPS2
        self._prev_lin_vel = lin
        contacts = np.zeros(len(R.LEGS), dtype=bool)
        for c in p.getContactPoints(self.body, self.plane):
            slot = self._foot_slot.get(c[3])
            if slot is not None:
                contacts[slot] = True
        return SimState(
            time_s=self.time_s, position=position, velocity=velocity, effort=effort,
            imu_orientation=np.array(quat), imu_angular_velocity=rot.T @ ang,
            imu_linear_acceleration=rot.T @ accel_world, base_position=np.array(pos),
            base_linear_velocity=rot.T @ lin, base_angular_velocity=rot.T @ ang,
            foot_contacts=contacts, energy_j=energy, positive_work_j=work, clamped=n_clamped)

    # --- inspection ---------------------------------------------------------------
    def closure_gaps_m(self) -> np.ndarray:
        """Distance between the two closure points of each leg [m], in robot.LEGS order."""
        pivots = closure_pivots()
        gaps = []
        for hip, knee in self._closure_links:
            a = self._link_point(hip, pivots["lower_hip"])
            b = self._link_point(knee, pivots["lower_knee"])
            gaps.append(float(np.linalg.norm(a - b)))
        return np.array(gaps)

    def _link_point(self, link: int, local: np.ndarray) -> np.ndarray:
        state = self.p.getLinkState(self.body, link, computeForwardKinematics=True)
        rot = np.array(self.p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return np.array(state[4]) + rot @ local

    def foot_positions_world(self) -> np.ndarray:
        """World position of each foot centre, shape (4, 3)."""
        return np.array([self.p.getLinkState(self.body, f, computeForwardKinematics=True)[4]
                         for f in self.foot_ids])

    def feet_in_hip_frames(self) -> np.ndarray:
        """Each foot centre in its leg's sagittal frame at the hip motor (x fwd, y up), (4, 2)."""
        out = []
        for leg, foot in zip(R.LEGS, self.foot_ids, strict=False):
            hip = self.p.getLinkState(self.body, self.joint_index[f"{leg}_abduction_joint"],
                                      computeForwardKinematics=True)
            rot = np.array(self.p.getMatrixFromQuaternion(hip[5])).reshape(3, 3)
            hip_pos = np.array(hip[4]) + rot @ self._hip_in_abduction[leg]
            foot_pos = self.p.getLinkState(self.body, foot, computeForwardKinematics=True)[4]
            local = rot.T @ (np.array(foot_pos) - hip_pos)
            out.append([local[0], local[2]])
        return np.array(out)

    def total_mass_kg(self) -> float:
        """Sum of all link masses as loaded."""
        p = self.p
        return sum(p.getDynamicsInfo(self.body, i)[0] for i in range(-1, p.getNumJoints(self.body)))

    def close(self) -> None:
        """Disconnect the client if this simulator created it (idempotent)."""
        if self._owns_client and self.p is not None:
            self.p.disconnect()
        self.p = None

