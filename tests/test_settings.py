"""Settings that mean what they say: validated where they enter, one home for defaults,
the YAML honoured, spine mode checked across the graph."""

import json
import math
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from stoch2_analysis.analyze import SETTINGS_FILE
from stoch2_analysis.bringup import child_env
from stoch2_analysis.demo import graph_parameters, run_graph
from stoch2_analysis.evaluate import EvalConfig
from stoch2_policy.action import joint_targets
from stoch2_policy.controllers import make_controller
from stoch2_policy.policy_node import check_policy_spine
from stoch2_sim import interfaces as I
from stoch2_sim import robot as R
from stoch2_sim.simulator import SimConfig, Simulator

DEMO_YAML = Path(__file__).resolve().parents[1] / "config" / "demo.yaml"
CHOICES = r"spine_mode must be one of \['active', 'rigid'\], got 'Rigid'"


def test_unknown_spine_mode_is_refused_by_simconfig_and_joint_targets():
    with pytest.raises(ValueError, match=CHOICES):
        SimConfig(spine_mode="Rigid")
    with pytest.raises(ValueError, match=CHOICES):
        joint_targets(np.array([0.15, 0.0, 0.15, 0.0, 0.0]), "Rigid")


def test_is_real_takes_finite_ints_and_floats_only():
    from stoch2_sim.config import is_real

    assert is_real(0) and is_real(-2.5) and is_real(1e300) and is_real(10**400)
    for bad in (True, False, math.nan, math.inf, -math.inf, "1.0", None, [1.0]):
        assert not is_real(bad), bad


def test_control_period_must_be_a_whole_number_of_physics_steps():
    assert SimConfig(control_dt_s=0.005, physics_dt_s=0.001).substeps == 5
    with pytest.raises(ValueError, match="control_dt_s 0.005 must be a whole multiple of "
                                         "physics_dt_s 0.002"):
        SimConfig(control_dt_s=0.005, physics_dt_s=0.002)


def test_parameter_ranges_name_the_parameter():
    spec = I.sim_parameter_specs()["friction"]
    assert spec.description == "foot-ground friction coefficient" and not spec.dynamic
    I.check_parameter("friction", 0.8, spec)
    with pytest.raises(ValueError, match=r"friction must be in \[0.0, 10.0\], got -1"):
        I.check_parameter("friction", -1, spec)


def test_spine_torque_limit_caps_only_the_spine_motors():
    sim = Simulator(SimConfig(spine_torque_limit_nm=0.5))
    target = np.zeros(R.NUM_MOTORS)
    target[list(R.SPINE_INDEX)] = [0.2, -0.2]  # 100 N m/rad * 0.2 rad = 20 N m wanted
    target[R.HIP_INDEX["fl"]] = 0.5  # 40 N m/rad * 0.5 rad = 20 N m wanted, 7 allowed
    effort = sim.step(target).effort
    sim.close()
    assert np.abs(effort[list(R.SPINE_INDEX)]).max() == pytest.approx(0.5)
    assert abs(effort[R.HIP_INDEX["fl"]]) == pytest.approx(R.TORQUE_LIMIT_NM)


def test_stamp_pairer_pairs_by_stamp_and_bounds_what_waits():
    pairer = I.StampPairer(keep=3)
    assert pairer.add(0, 10, "j10") is None
    assert pairer.add(1, 10, "i10") == ("j10", "i10")
    assert pairer.add(1, 20, "i20") is None and pairer.add(0, 30, "j30") is None
    assert pairer.add(0, 20, "j20") == ("j20", "i20")  # j30 is newer: it stays
    assert pairer.waiting() == 1
    for stamp in (40, 50, 60, 70):  # the IMU stopped: joints pile up, at most 3 kept
        pairer.add(0, stamp, f"j{stamp}")
    assert pairer.waiting() == 3 and pairer.dropped == 2  # j30, j40 evicted
    assert pairer.add(1, 60, "i60") == ("j60", "i60")  # j50 (older than a pair) dropped
    assert pairer.waiting() == 1 and pairer.dropped == 3


def test_a_policy_file_trained_with_another_spine_is_refused():
    check_policy_spine("rigid", make_controller("rigid"))
    check_policy_spine("active", make_controller("scripted"))  # no file, nothing to check
    with pytest.raises(ValueError, match=r"policy_node spine_mode 'active' but policy file "
                                         r".*rigid\.pt spine 'rigid'"):
        check_policy_spine("active", make_controller("rigid"))


def _node(module: str, *params: str) -> list[str]:
    cmd = [sys.executable, "-m", module, "--ros-args"]
    for p in params:
        cmd += ["-p", p]
    return cmd


def test_sim_node_refuses_an_unknown_spine_mode_and_an_out_of_range_value():
    for param, text in (("spine_mode:=Rigid", CHOICES.replace("\\", "")),
                        ("friction:=-1.0", "friction out of range Min: 0.0, Max: 10.0"),
                        ("friction:=-1", "friction must be in [0.0, 10.0], got -1")):
        out = subprocess.run(_node("stoch2_sim.sim_node", param), env=child_env(),
                             capture_output=True, text=True, timeout=60)
        assert out.returncode == 2 and text in out.stderr, out.stderr


def test_recorder_node_refuses_a_poll_period_out_of_range(tmp_path):
    out = subprocess.run(_node("stoch2_analysis.recorder_node", f"out:={tmp_path / 'bag'}",
                               "poll_period_s:=0.0"), env=child_env(), capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 2, out.stderr
    assert "poll_period_s out of range Min: 0.001, Max: 1.0" in out.stderr, out.stderr


def test_policy_node_refuses_a_driver_with_another_spine_mode():
    sim = subprocess.Popen(_node("stoch2_sim.sim_node", "mode:=realtime", "spine_mode:=rigid",
                                 "wait_subscribers:=0"), env=child_env(),
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        out = subprocess.run(_node("stoch2_policy.policy_node", "spine_mode:=active",
                                   "driver_wait_s:=50.0"),
                             env=child_env(), capture_output=True, text=True, timeout=60)
    finally:
        sim.terminate()
        sim.wait(timeout=20)
    assert out.returncode == 2, out.stderr
    assert ("spine mode mismatch: policy_node spine_mode 'active' but sim_node spine_mode "
            "'rigid'") in out.stderr


class SlowDriver:
    """A driver stand-in, in-process on its own context: answers its first spine_mode
    request after `delay_s`, publishes states when asked, and times each command's
    arrival."""

    def __init__(self, delay_s: float):
        import threading

        import rclpy
        from rcl_interfaces import srv
        from rcl_interfaces.msg import ParameterType, ParameterValue
        from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
        from rclpy.executors import MultiThreadedExecutor
        from sensor_msgs.msg import Imu, JointState

        from stoch2_sim.ros_node import qos_profile

        self.delay_s, self.answered_at, self.commands = delay_s, None, []
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("slow_driver", context=self.context,
                                      start_parameter_services=False)

        def get_parameters(request, response):
            if self.answered_at is None:
                time.sleep(self.delay_s)
                self.answered_at = time.monotonic()
            response.values = [ParameterValue(type=ParameterType.PARAMETER_STRING,
                                              string_value="active")]
            return response

        self.node.create_service(srv.GetParameters, "/slow_driver/get_parameters",
                                 get_parameters, callback_group=MutuallyExclusiveCallbackGroup())
        others = {"list_parameters": srv.ListParameters,  # the rest a node offers
                  "describe_parameters": srv.DescribeParameters,
                  "get_parameter_types": srv.GetParameterTypes,
                  "set_parameters": srv.SetParameters,
                  "set_parameters_atomically": srv.SetParametersAtomically}
        for service, kind in others.items():
            self.node.create_service(kind, f"/slow_driver/{service}",
                                     lambda request, response: response)
        self.node.create_subscription(JointState, I.JOINT_COMMANDS.name,
                                      lambda msg: self.commands.append(time.monotonic()),
                                      qos_profile(I.JOINT_COMMANDS.qos))
        self.joints = self.node.create_publisher(JointState, I.JOINT_STATES.name,
                                                 qos_profile(I.JOINT_STATES.qos))
        self.imu = self.node.create_publisher(Imu, I.IMU.name, qos_profile(I.IMU.qos))
        self.joint_msg, self.imu_msg = JointState(name=list(R.MOTOR_JOINTS)), Imu()
        self.joint_msg.position = [0.0] * R.NUM_MOTORS
        self.joint_msg.velocity = [0.0] * R.NUM_MOTORS
        self.joint_msg.effort = [0.0] * R.NUM_MOTORS
        self.imu_msg.orientation.w = 1.0
        self.executor = MultiThreadedExecutor(num_threads=2, context=self.context)
        self.executor.add_node(self.node)  # every entity exists before the spin starts
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def publish_state(self, k: int) -> None:
        for msg in (self.joint_msg, self.imu_msg):
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 10_000_000, 10**9)
        self.joints.publish(self.joint_msg)
        self.imu.publish(self.imu_msg)

    def close(self) -> None:
        self.executor.shutdown()
        self.thread.join(timeout=10)
        self.node.destroy_node()
        self.context.try_shutdown()


def test_the_policy_node_answers_no_state_before_its_driver_check_ends(tmp_path):
    driver = SlowDriver(delay_s=1.5)  # longer than the policy's resend period
    log = tmp_path / "policy.log"
    with open(log, "w") as out:
        proc = subprocess.Popen(_node("stoch2_policy.policy_node", "driver_node:=slow_driver",
                                      "driver_wait_s:=30.0"), env=child_env(), stdout=out,
                                stderr=subprocess.STDOUT)
    try:
        k, deadline = 0, time.time() + 60
        while len(driver.commands) < 20 and time.time() < deadline and proc.poll() is None:
            driver.publish_state(k)  # states all along, from before the check starts
            k += 1
            time.sleep(0.01)
        assert len(driver.commands) >= 20, log.read_text()
        # (before: 20 commands within the 1.5 s the driver took to answer, none after it)
        assert driver.answered_at is not None, "commands came before the driver answered"
        assert min(driver.commands) > driver.answered_at, log.read_text()
        assert "spine_mode 'active' matches slow_driver's" in log.read_text()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        driver.close()


def _edited_template(tmp_path, **sim_values) -> Path:
    params = yaml.safe_load(DEMO_YAML.read_text())
    params["sim_node"]["ros__parameters"].update(sim_values)
    path = tmp_path / "demo.yaml"
    path.write_text(yaml.safe_dump(params))
    return path


def test_graph_parameters_keep_the_template_and_fill_the_rest_from_simconfig(tmp_path):
    params = graph_parameters(EvalConfig(spine="rigid", seed=3),
                              _edited_template(tmp_path, friction=0.8, kp=1), 2.0)
    sim = params["sim_node"]["ros__parameters"]
    assert (sim["friction"], sim["kp"], sim["spine_mode"], sim["seed"]) == (0.8, 1.0,
                                                                             "rigid", 3)
    assert sim["kd"] == SimConfig().kd and sim["duration_s"] == 2.0  # not named: default
    assert sim["wait_subscribers"] == 2  # the template's


def test_a_friction_edit_in_demo_yaml_reaches_the_running_sim(tmp_path):
    overrides = {"sim_node": {"stats_file": str(tmp_path / "sim_stats.json")}}
    template = _edited_template(tmp_path, friction=0.8)
    run_graph(EvalConfig(seconds=0.5), tmp_path / "run", template, overrides)
    recorded = yaml.safe_load((tmp_path / "run" / "bag" / SETTINGS_FILE).read_text())
    assert recorded["sim_node"]["ros__parameters"]["friction"] == 0.8
    stats = json.loads((tmp_path / "sim_stats.json").read_text())
    assert stats["sim_config"]["friction"] == 0.8  # what the sim node ran with
    shutil.rmtree(tmp_path / "run")


def test_parameters_carry_descriptors_and_refuse_changes_that_would_be_ignored():
    import rclpy
    from rclpy.parameter import Parameter

    from stoch2_policy.policy_node import DEFAULTS, SPECS
    from stoch2_sim.ros_node import read_parameters

    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node("descriptor_check", context=context)
        values = read_parameters(node, I.parameter_defaults(), I.sim_parameter_specs())
        assert values["friction"] == SimConfig().friction
        described = node.describe_parameter("friction")
        assert described.description == "foot-ground friction coefficient"
        assert described.read_only and described.floating_point_range[0].to_value == 10.0
        result = node.set_parameters([Parameter("kp", value=10.0)])[0]
        assert not result.successful and node.get_parameter("kp").value == SimConfig().kp
        policy = rclpy.create_node("descriptor_check_policy", context=context)
        read_parameters(policy, DEFAULTS, SPECS)
        assert not policy.describe_parameter("v_des").read_only  # the one live setting
        assert policy.describe_parameter("spine_mode").read_only
        node.destroy_node()
        policy.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def test_the_recorder_keeps_a_backlog_deeper_than_the_topic_depth(tmp_path):
    """A take that comes late (a loaded machine, a fast lockstep graph) must find every state
    published since the last one, not the newest QoS-depth (100) of them."""
    import time

    import rclpy
    from rclpy.duration import Duration
    from sensor_msgs.msg import JointState

    from stoch2_analysis.bag_reader import read_bag
    from stoch2_analysis.recorder_node import READER_DEPTH, RecorderNode
    from stoch2_sim.ros_node import qos_profile

    bag, count = tmp_path / "bag", 600
    assert I.JOINT_STATES.qos.depth < count <= READER_DEPTH
    rclpy.init(args=["--ros-args", "-p", f"out:={bag}", "-p", "topics:=[/joint_states]"])
    try:
        recorder = RecorderNode()  # never spun here: nothing is taken until finish()
        source = rclpy.create_node("backlog_source")
        pub = source.create_publisher(JointState, I.JOINT_STATES.name,
                                      qos_profile(I.JOINT_STATES.qos))
        deadline = time.monotonic() + 10.0
        while pub.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        msg = JointState(name=list(R.MOTOR_JOINTS), position=[0.0] * R.NUM_MOTORS)
        for k in range(count):
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * 10_000_000, 10**9)
            pub.publish(msg)
            if k % 50 == 49:
                time.sleep(0.02)  # 2 500 states a second, about a lockstep graph's pace
        pub.wait_for_all_acked(Duration(seconds=10.0))
        recorder.finish()
        source.destroy_node()
        recorder.destroy_node()
    finally:
        rclpy.shutdown()
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
              for _, m in read_bag(bag)[I.JOINT_STATES.name]]
    assert stamps == [k * 10_000_000 for k in range(count)]
