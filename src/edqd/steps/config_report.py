"""`edqd config-report`: the resolved config as YAML and HTML, for the report."""

from __future__ import annotations

import argparse
from dataclasses import dataclass

from edqd.steps._common import out_names
from edqd.steps._config import ConfigSource, read_config


@dataclass(frozen=True)
class Settings(ConfigSource):
    """The settings file is the whole resolved config (as the workflow resolved it, in config.yaml's order)."""


def main(args: argparse.Namespace) -> int:
    """Write config.yaml and/or config.html: lists of scalars on one line, mappings as blocks."""
    import yaml

    from edqd._io import atomic_write_bytes
    from edqd.viz.pages import config_page

    cfg = read_config(args)
    for p in args.out:
        out_names([p], {"config": (".yaml", ".html")})

    class _Dumper(yaml.SafeDumper):  # lists of numbers or strings on one line, mappings as blocks
        pass

    def _list(dumper, data):
        flow = all(not isinstance(x, dict | list) for x in data)
        return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)

    _Dumper.add_representer(list, _list)
    text = yaml.dump(cfg, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=100)
    for p in args.out:
        if p.suffix == ".yaml":
            atomic_write_bytes(p, text.encode())
        else:
            atomic_write_bytes(p, config_page(text, str(cfg.get("preset", "paper"))).encode())
    return 0
