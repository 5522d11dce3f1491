"""`edqd animate`: a GIF (or MP4) of one lifetime of a run, robots coloured by behaviour cell."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd._validate import MAX_GENERATIONS, MAX_LIFETIME, ConfigFileError
from edqd.steps._common import setting
from edqd.steps._config import ConfigSource, run_config
from edqd.steps._preset import naming_the_preset


@dataclass(frozen=True)
class Settings(ConfigSource):
    """The run config is the settings file; the flags pick the run, the lifetime and the frames."""

    seed: int = 0
    out: str = "figures/anim.gif"  # a named folder (made if missing), not the current directory
    # None: the last, run.generations - 1, or the state's
    generations: int | None = setting(None, kind=int, lo=0, hi=MAX_GENERATIONS)
    every: int = setting(4, kind=int, lo=1, hi=MAX_LIFETIME)
    fps: float = setting(20.0, kind=float, lo=0, hi=1000)
    dpi: int = setting(100, kind=int, lo=10, hi=1200)


def main(args: argparse.Namespace) -> int:
    """Animate one lifetime of run (``--treatment``, ``--seed``); print the file's path."""
    from edqd.viz.animation import animate_run

    if args.svg is not None and args.out.suffix.lower() != ".gif":
        raise ConfigFileError(f"--svg: needs --out to be a .gif, got {args.out.name}")
    cfg = run_config(args)
    with naming_the_preset(args):  # a state of another preset: said with that preset
        path = animate_run(cfg, args.treatment, args.seed, args.out, generations=args.generations, state=args.state,
                           every=args.every, fps=args.fps, dpi=args.dpi)
    if args.svg is not None:
        from edqd._io import atomic_write_bytes
        from edqd.viz.pages import gif_svg

        atomic_write_bytes(args.svg, gif_svg(path).encode())
    print(path)
    return 0
