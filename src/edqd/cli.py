"""The ``edqd`` command: one run, pictures of the arena, and the analysis steps the workflow calls.

Every subcommand checks its input before any simulation and exits with status 2 and a one-line
message naming the bad field.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from edqd.config import ConfigFileError, RunConfig, load_config


def _read_config(args: argparse.Namespace) -> dict:
    if getattr(args, "config_json", None):
        try:
            return json.loads(args.config_json)
        except json.JSONDecodeError as e:
            raise ConfigFileError(f"--config-json: not valid JSON ({e})") from e
    return load_config(args.config, args.preset)


def _add_config_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", default="config.yaml", help="YAML config (default: config.yaml)")
    p.add_argument("--preset", default=None, help="preset of the config to apply: smoke, quick, ... (default: paper)")
    p.add_argument("--config-json", default=None, help="the resolved config as JSON (used by the workflow)")


def cmd_run(args: argparse.Namespace) -> int:
    from edqd.run import run

    cfg = RunConfig.from_dict(_read_config(args))
    if args.generations is not None:
        cfg = RunConfig(cfg.sim, cfg.evo, cfg.lifetime, args.generations, cfg.checkpoint_every, cfg.log_every)
    run(cfg, args.treatment, args.seed, args.out)
    return 0


def cmd_snapshot(args: argparse.Namespace) -> int:
    from edqd.sim import Swarm, snapshot

    cfg = RunConfig.from_dict(_read_config(args))
    sw = Swarm(cfg.sim, args.seed)
    sw.step(args.iterations)
    zoom = tuple(args.zoom) if args.zoom else None
    path = snapshot(sw, args.out, rays=args.rays, zoom=zoom)
    print(path)
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="edqd", description=__doc__)
    ap.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("run", help="one run of one treatment and seed: run.npz and history.csv")
    _add_config_args(p)
    p.add_argument("--treatment", required=True, help="EDQD-R, EDQD-M1, EDQD-M2, EDQD-M3 or mEDEA-fps")
    p.add_argument("--seed", required=True, type=int, help="integer >= 0")
    p.add_argument("--out", required=True, type=Path, help="output directory of the run")
    p.add_argument("--generations", type=int, default=None, help="override run.generations")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("snapshot", help="PNG of the arena after some iterations with random controllers")
    _add_config_args(p)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--iterations", type=int, default=300)
    p.add_argument("--rays", action="store_true", help="draw the 12 sensor rays of every robot")
    p.add_argument("--zoom", type=float, nargs=3, metavar=("X", "Y", "HALF_WIDTH"), help="zoom on a square")
    p.add_argument("--out", type=Path, default=Path("arena.png"))
    p.set_defaults(func=cmd_snapshot)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError) as e:  # config, treatment, seed and file errors name their field
        print(f"edqd {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
