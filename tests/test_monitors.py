"""Monitors are a plugin point: a monitor registered through ``colloidkit_register_monitors``
is asked every step, can stop a run with its own reason, restart it from another state, and
adds its keys and flags to the summary."""

from __future__ import annotations

import importlib
import types

import numpy as np
from conftest import BUILTIN_MODULES

from colloidkit.config import parse_config
from colloidkit.core.hookspecs import hookimpl
from colloidkit.core.interfaces import Monitor, Restart, Stop
from colloidkit.core.registry import build_registry
from colloidkit.engine.runner import integrate

#: A quick run: dilute fcc2 at a high rate reaches its cycle boundaries in few steps.
QUICK = {"flow": {"mode": "rate", "shear_rate": 0.5}, "run": {"max_cycles": 40}}


def _registry_with(*classes: type):
    mod = types.ModuleType("fake_monitors")

    @hookimpl
    def colloidkit_register_monitors():
        return list(classes)

    mod.colloidkit_register_monitors = colloidkit_register_monitors
    modules = {k: importlib.import_module(v) for k, v in BUILTIN_MODULES.items()}
    return build_registry({**modules, "test:monitors": mod})


class StopAfterTwoCycles(Monitor):
    name = "stop_after_two_cycles"

    def start(self, run) -> None:
        self.steps_seen = 0

    def observe(self, run) -> None:
        self.steps_seen += 1

    def at_cycle(self, run):
        return Stop("two_cycles") if len(run.boundaries) - 1 >= 2 else None

    def summary(self, run) -> dict:
        return {"stop_after_two_cycles_steps": self.steps_seen}

    def flags(self, run) -> list[str]:
        return ["stopped by a plugin monitor"]


def test_plugin_monitor_registered_through_the_hook_stops_the_run(base_config):
    reg = _registry_with(StopAfterTwoCycles)
    assert reg.monitors() == [StopAfterTwoCycles]
    config = parse_config({**base_config, **QUICK}, reg)
    result = integrate(config, reg=reg)
    s = result.summary
    assert s["stop_reason"] == "two_cycles" and not s["steady"]
    assert len(result.boundaries) == 3  # the initial state and two completed cycles
    assert s["stop_after_two_cycles_steps"] == s["steps"]  # it observed every accepted step
    assert s["flags"][-1] == "stopped by a plugin monitor"


class ShrinkOnce(Monitor):
    """Restarts once, after 5 steps, from the lattice sheared back by 1e-3 (X -> (I - 1e-3
    e1 e2^T) X, same volume)."""

    name = "shrink_once"

    def start(self, run) -> None:
        self.done = False

    def at_step(self, run):
        if self.done or run.steps < 5:
            return None
        self.done = True
        df = np.zeros((3, 3))
        df[0, 1] = -1e-3
        return Restart(run.deformed(df))


def test_plugin_monitor_restart_changes_the_trajectory(base_config, builtin_registry):
    config = parse_config({**base_config, **QUICK, "run": {"max_cycles": 2}}, builtin_registry)
    plain = integrate(config, reg=builtin_registry).summary
    kicked = integrate(config, reg=_registry_with(ShrinkOnce)).summary
    assert kicked["final_strain"] >= 2 * plain["strain_period"]
    assert kicked["final_time"] != plain["final_time"]


def test_a_monitor_plugin_of_the_wrong_base_class_is_refused():
    class NotAMonitor:
        name = "not_a_monitor"

    reg = _registry_with(NotAMonitor)
    assert "not a Monitor" in reg.broken["test:monitors"]
    assert reg.monitors() == []
