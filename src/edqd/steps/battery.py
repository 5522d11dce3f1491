"""`edqd battery`: a run's final swarm after one or more named changes of the battery, each from its final state."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd._validate import MAX_GENERATIONS, ConfigFileError
from edqd.steps._common import config_json, setting
from edqd.steps._config import ConfigSource, run_config
from edqd.steps._preset import naming_the_preset


@dataclass(frozen=True)
class Settings(ConfigSource):
    """The run's config is the settings file, ``--battery-json`` the changes'; K generations after the change.

    The keys of ``--battery-json`` (poison_value, relocate_min_radius, relocate_distance_value, scarcity_counts,
    deploy_maps) are checked, with their defaults, where they are used (edqd.changes, edqd.battery).
    """

    generations: int = setting(None, kind=int, lo=1, hi=MAX_GENERATIONS)  # required
    battery_json: str | None = None


def battery_params(text: str | None) -> dict:
    """``--battery-json``: the changes' parameters and what the maps hold when the library is deployed."""
    if not text:
        return {}
    s = config_json(text)
    if not isinstance(s, dict):
        raise ConfigFileError(f"--battery-json: got {type(s).__name__}, allowed: a JSON object")
    return s


def main(args: argparse.Namespace) -> int:
    """Every change of ``--change`` checked before the first simulation, then each run into its ``--out``."""
    from edqd.battery import DEPLOY_MAPS, battery_run, check_deploy_maps
    from edqd.changes import change_named

    params = battery_params(args.battery_json)
    deploy_maps = check_deploy_maps(params.get("deploy_maps", DEPLOY_MAPS[0]))
    changes = [change_named(name, params) for name in args.change]
    if len(args.out) != len(changes):
        raise ConfigFileError(f"--out: got {len(args.out)} directories, allowed: one per --change ({len(changes)})")
    cfg = run_config(args)
    for change in changes:  # every check before the first simulation
        change.check(cfg.sim.token_counts)
    with naming_the_preset(args):  # a run of another preset's final state: said with that preset
        for change, out in zip(changes, args.out, strict=True):
            battery_run(cfg, args.treatment, args.seed, args.run_dir, out, change, args.generations,
                        deploy=not args.no_deploy, deploy_maps=deploy_maps)
    return 0
