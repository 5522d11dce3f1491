"""The numbers the documents state that the code knows (the presets' sizes), written from config.yaml.

A document marks each such number, and this script fills it in, so that config.yaml is its one source:

- a block ``<!-- doc_numbers: presets -->`` ... ``<!-- /doc_numbers -->``: the table of the presets;
- an inline value ``<!--n:PRESET.FIELD-->VALUE<!--/n-->``, FIELD one of FIELDS (e.g. ``paper.runs``).

    python scripts/doc_numbers.py            # check: exit 1 and name every stale number (tests/test_doc_numbers.py)
    python scripts/doc_numbers.py --write    # write them into the documents

The documents are DOCS (paths from the repository's root); a marker with an unknown name is an error.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
DOCS = ["README.md", "docs/performance.md", "benchmarks/README.md"]
PRESETS = ["smoke", "quick", "paper"]
BLOCK = re.compile(r"(<!-- doc_numbers: (?P<name>[a-z_]+) -->\n)(?P<body>.*?)(<!-- /doc_numbers -->)", re.S)
INLINE = re.compile(r"(<!--n:(?P<key>[a-z_]+\.[a-z_]+)-->)(?P<body>[^<]*)(<!--/n-->)")


def deep_merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    """edqd.config.deep_merge, here so that the script needs only PyYAML."""
    out = dict(base)
    for k, v in over.items():
        out[k] = deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def preset_config(cfg: dict[str, Any], preset: str) -> dict[str, Any]:
    """config.yaml with one preset merged in, as the workflow resolves it (``paper``: no preset)."""
    base = {k: v for k, v in cfg.items() if k != "presets"}
    return base if preset == "paper" else deep_merge(base, cfg["presets"][preset])


def fields(c: dict[str, Any]) -> dict[str, str]:
    """FIELD -> its value as the documents print it."""
    sim, run = c["sim"], c["run"]
    n_treatments, seeds = len(c["treatments"]), int(c["seeds"])
    return {
        "treatments": str(n_treatments),
        "seeds": str(seeds),
        "runs": str(n_treatments * seeds),
        "robots": str(sim.get("n_robots", 200)),
        "tokens": " + ".join(str(t) for t in sim["token_counts"]),
        "generations": str(run["generations"]),
        "lifetime": str(run["lifetime"]),
        "battery_generations": str(c["battery"]["generations"]),
    }


FIELDS = list(fields(preset_config(yaml.safe_load((ROOT / "config.yaml").read_text()), "paper")))


def presets_table(values: dict[str, dict[str, str]]) -> str:
    """The README's table of the presets (block ``presets``)."""
    lines = ["| preset | runs (treatments x seeds) | robots | tokens | generations x iterations "
             "| battery: generations |",
             "|---|---|---|---|---|---|"]
    for p in PRESETS:
        v = values[p]
        lines.append(f"| `{p}` | {v['runs']} ({v['treatments']} x {v['seeds']}) | {v['robots']} | {v['tokens']} | "
                     f"{v['generations']} x {v['lifetime']} | {v['battery_generations']} |")
    return "\n".join(lines) + "\n"


def values_from(config_path: Path) -> dict[str, dict[str, str]]:
    """PRESET -> FIELD -> value, from a config.yaml."""
    cfg = yaml.safe_load(config_path.read_text())
    return {p: fields(preset_config(cfg, p)) for p in PRESETS}


def render(text: str, values: dict[str, dict[str, str]], where: str) -> str:
    """``text`` with every marked number written from ``values``; an unknown marker raises ValueError."""
    blocks = {"presets": presets_table}

    def block(m: re.Match) -> str:
        if m["name"] not in blocks:
            raise ValueError(f"{where}: unknown block {m['name']!r}, known: {sorted(blocks)}")
        return m[1] + blocks[m["name"]](values) + m[4]

    def inline(m: re.Match) -> str:
        preset, field = m["key"].split(".")
        if preset not in values or field not in values[preset]:
            raise ValueError(f"{where}: unknown number {m['key']!r}: PRESET.FIELD, PRESET in {PRESETS}, "
                             f"FIELD in {FIELDS}")
        return m[1] + values[preset][field] + m[4]

    return INLINE.sub(inline, BLOCK.sub(block, text))


def main(argv: list[str] | None = None) -> int:
    """Check (or, with --write, write) every marked number of DOCS; 1 when one is stale."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="write the numbers into the documents")
    ap.add_argument("--root", type=Path, default=ROOT, help="the repository's root (its config.yaml and DOCS)")
    a = ap.parse_args(argv)
    values = values_from(a.root / "config.yaml")
    stale = []
    for rel in DOCS:
        path = a.root / rel
        if not path.exists():
            continue
        text = path.read_text()
        new = render(text, values, rel)
        if new != text:
            stale.append(rel)
            if a.write:
                path.write_text(new)
    if stale and not a.write:
        print(f"doc_numbers: stale numbers in {', '.join(stale)}: run `python scripts/doc_numbers.py --write`",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
