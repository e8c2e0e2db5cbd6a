"""rclpy helpers shared by every node of the stack (QoS, stamps, parameters, signals)."""

from __future__ import annotations

import gc
import os
import signal
import sys
import time
from contextlib import contextmanager

import rclpy
from builtin_interfaces.msg import Time
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterValueException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from stoch2_sim import interfaces as I


def qos_profile(spec: I.QosSpec) -> QoSProfile:
    """interfaces.QosSpec -> rclpy QoSProfile (the one conversion every node uses)."""
    return QoSProfile(
        depth=spec.depth,
        reliability=ReliabilityPolicy.get_from_short_key(spec.reliability),
        history=HistoryPolicy.get_from_short_key(spec.history),
        durability=DurabilityPolicy.get_from_short_key(spec.durability))


def stamp_msg(stamp_ns: int) -> Time:
    """Stamp [ns] -> builtin_interfaces/Time."""
    sec, nanosec = I.split_stamp(stamp_ns)
    return Time(sec=sec, nanosec=nanosec)


def set_rt_priority(node: Node, priority: int) -> None:
    """Run every thread of this process (the spinning one and the DDS ones that deliver
    its messages) under SCHED_FIFO at `priority` (1-99), as `chrt -f` starts a robot's
    driver; 0 leaves the scheduling alone. A refusal (no CAP_SYS_NICE) is logged."""
    if priority <= 0:
        return
    try:
        for tid in os.listdir("/proc/self/task"):
            os.sched_setscheduler(int(tid), os.SCHED_FIFO, os.sched_param(priority))
    except (OSError, AttributeError) as exc:
        node.get_logger().warning(f"rt_priority {priority} refused ({exc}): normal scheduling")
        return
    node.get_logger().info(f"threads under SCHED_FIFO priority {priority}")


class GcPauses:
    """The garbage collector's runs in this process, timed through `gc.callbacks`.

    A loop that keeps wall time must know how long the collector stopped it: a full
    collection walks every container object alive, and a policy node holds about 180 000
    of them after importing rclpy and torch (110-160 ms a full pass, measured here).
    """

    def __init__(self):
        self.collections = self.full_collections = 0
        self.max_ms = 0.0
        self._t0: float | None = None
        gc.callbacks.append(self._on_gc)

    def _on_gc(self, phase: str, info: dict) -> None:
        if phase == "start":
            self._t0 = time.perf_counter()
        elif self._t0 is not None:
            self.max_ms = max(self.max_ms, (time.perf_counter() - self._t0) * 1e3)
            self.collections += 1
            self.full_collections += info.get("generation") == 2
            self._t0 = None

    def summary(self) -> dict:
        """Counts and the longest pause [ms], for a node's stats file."""
        return {"gc_collections": self.collections,
                "gc_full_collections": self.full_collections,
                "gc_pause_ms_max": round(self.max_ms, 3)}

    def close(self) -> None:
        """Stop timing (the callback is removed)."""
        if self._on_gc in gc.callbacks:
            gc.callbacks.remove(self._on_gc)


def freeze_startup_objects() -> None:
    """Collect once, then move every object alive into the collector's permanent
    generation (`gc.freeze`), so that later collections walk only what the loop itself
    allocates, not the modules, messages types and networks built at start-up."""
    callbacks = gc.callbacks[:]  # (this collection is start-up's, not the loop's: untimed)
    gc.callbacks.clear()
    try:
        gc.collect()
    finally:
        gc.callbacks.extend(callbacks)
    gc.freeze()


def make_executor():
    """The executor every node spins: rclpy's EventsExecutor (C++ event queue).

    The profile of the lockstep graph (py-spy, docs/interfaces.md) had each process
    spending about a fifth of its CPU rebuilding the SingleThreadedExecutor's wait set
    for every message; the events executor dispatches a message without it (lockstep
    290 -> 440 steps/s measured here)."""
    return EventsExecutor()


def catch_signals() -> tuple[list[int], dict]:
    """From now on SIGINT/SIGTERM append their number to the returned list; also returns
    the handlers they had."""
    caught: list[int] = []
    before = {sig: signal.signal(sig, lambda signum, frame: caught.append(signum))
              for sig in (signal.SIGINT, signal.SIGTERM)}
    return caught, before


@contextmanager
def signals_as_flag():
    """Within the block SIGINT/SIGTERM append their number to the yielded list instead of
    raising; the previous handlers come back at its end.

    A KeyboardInterrupt thrown into rclpy's own code (between taking and releasing a
    handle, say) can leave the node unable to be destroyed; a flag the caller checks
    between rclpy calls cannot."""
    caught, before = catch_signals()
    try:
        yield caught
    finally:
        for sig, handler in before.items():
            signal.signal(sig, handler)


def wait_until(ready, timeout_s: float, poll_s: float = 0.05) -> bool:
    """Poll ready() until it is true or timeout_s [s] of wall time passed; returns ready().

    For start-up waits: a SIGINT/SIGTERM meanwhile raises KeyboardInterrupt from here,
    outside rclpy (see signals_as_flag), which run_node turns into exit code 130."""
    deadline = time.monotonic() + timeout_s
    with signals_as_flag() as caught:
        while not caught and not (done := bool(ready())) and time.monotonic() < deadline:
            time.sleep(poll_s)
    if caught:
        raise KeyboardInterrupt
    return done


def spin_until_signal(node: Node, done=lambda: False, tick=lambda: 0.05,
                      caught: list[int] | None = None) -> int | None:
    """Spin until SIGINT/SIGTERM or done(); returns the signal number, if any.

    tick() runs between callbacks and returns how long [s] the next wait may last.
    caught: the list of a catch_signals() the caller installed before its own start-up
    steps (a signal already in it ends the spin at once); None: install one now.

    Call after rclpy.init(signal_handler_options=SignalHandlerOptions.NO), so that a
    signal never lands inside a callback and the node can finish cleanly. Before the
    loop, the objects built at start-up are frozen out of the garbage collector's reach
    (freeze_startup_objects).
    """
    if caught is None:  # kept after the loop: a second Ctrl-C must not cut finish()
        caught, _ = catch_signals()
    executor = make_executor()
    executor.add_node(node)
    freeze_startup_objects()
    try:
        while not caught and not done() and rclpy.ok():
            executor.spin_once(timeout_sec=tick())
    finally:
        executor.remove_node(node)
        executor.shutdown()
    return caught[0] if caught else None


def log_final(node: Node, text: str) -> None:
    """Log at exit: through rclpy while the context lives, else to stderr."""
    if rclpy.ok():
        node.get_logger().info(text)
    else:
        print(f"[{node.get_name()}] {text}", file=sys.stderr)


def descriptor(spec: I.ParamSpec | None) -> ParameterDescriptor:
    """The rclpy descriptor of a parameter: description, range, read-only unless dynamic.

    dynamic_typing stays on so that YAML ints are accepted for floats; ranges are checked
    by interfaces.check_parameter (rclpy skips them for an int given to a float)."""
    spec = spec or I.ParamSpec("")
    out = ParameterDescriptor(dynamic_typing=True, description=spec.description,
                              read_only=not spec.dynamic)
    if spec.low is not None and spec.high is not None:
        if isinstance(spec.low, int) and isinstance(spec.high, int):
            out.integer_range = [IntegerRange(from_value=spec.low, to_value=spec.high)]
        else:
            out.floating_point_range = [FloatingPointRange(from_value=float(spec.low),
                                                           to_value=float(spec.high))]
    return out


def read_parameters(node: Node, defaults: dict,
                    specs: dict[str, I.ParamSpec] | None = None) -> dict:
    """Declare `defaults` as parameters (ints accepted for floats) and read them back.

    A value outside its spec's range raises ValueError naming the parameter."""
    specs = specs or {}
    for name, value in defaults.items():
        try:
            node.declare_parameter(name, value, descriptor(specs.get(name)))
        except InvalidParameterValueException as exc:
            raise ValueError(f"{name}: {exc}") from exc
    values = {name: node.get_parameter(name).value for name in defaults}
    for name, value in values.items():
        if name in specs:
            I.check_parameter(name, value, specs[name])
    return {name: float(v) if isinstance(defaults[name], float) and isinstance(v, int) else v
            for name, v in values.items()}


def run_node(name: str, make_node, spin=spin_until_signal, args: list[str] | None = None) -> int:
    """Entry-point body of every node: init, build, spin, then `node.finish()` and shut down.

    A ValueError while building or spinning (bad parameters, a bad file) becomes a one-line
    error and exit code 2; a Ctrl-C before the spin loop (the policy node waiting for its
    driver, say) a one-line message and exit code 130. rclpy's own signal handlers stay off
    (see spin_until_signal).
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = make_node()
        spin(node)
    except ValueError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # Ctrl-C before spin_until_signal's own handlers (start-up waits)
        print(f"{name}: interrupted while starting", file=sys.stderr)
        return 130
    finally:
        if node is not None:
            node.finish()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0
