"""Config files read strictly: bounded size, UTF-8, no YAML aliases, no duplicate keys.

A config file may come from anyone (a results folder, a paper's supplement). PyYAML's ``safe_load`` runs no
code, but it accepts an alias bomb (a few lines whose aliases expand to billions of values once anything walks
them: the schema check, an error message) and keeps the last of two equal keys without a word
(``generations: 8`` then ``generations: 3`` runs 3 generations). Both are refused here, naming the line, before
any value is used; so is a file too large to be a config, read no further than the limit (``/dev/zero``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from edqd._validate import ConfigFileError

MAX_CONFIG_BYTES = 1 << 20
"""The largest config file read (1 MiB; config.yaml with every comment is about 12 KiB)."""


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses anchors, aliases and a key given twice in one mapping."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.constructor.ConstructorError(
                None, None, f"a YAML alias (*{event.anchor}) is not allowed in a config: write the value out",
                event.start_mark)
        event = self.peek_event()
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            raise yaml.constructor.ConstructorError(
                None, None, f"a YAML anchor (&{anchor}) is not allowed in a config: write the value out",
                event.start_mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                raise yaml.constructor.ConstructorError(
                    None, None, "a mapping key must be a plain value", key_node.start_mark) from None
            line = key_node.start_mark.line + 1
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {str(key)[:40]!r} given twice in one mapping (first on line {seen[key]})",
                    key_node.start_mark)
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


def load_yaml(text: str, where: str) -> Any:
    """Parse config ``text`` strictly; ConfigFileError naming ``where`` and the line on any refusal."""
    try:
        return yaml.load(text, Loader=_StrictLoader)  # a SafeLoader: no object is constructed from tags
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = " ".join(str(getattr(e, "problem", None) or e).split())
        if not isinstance(e, yaml.constructor.ConstructorError):  # a syntax error, not one of our refusals
            problem = f"not valid YAML: {problem}"
        raise ConfigFileError(f"config: {where}{at}: {problem}") from None


def read_config_text(path: Path | str, limit: int = MAX_CONFIG_BYTES) -> str:
    """The text of config file ``path``, read no further than ``limit`` bytes; errors name the file."""
    path = Path(path)
    try:
        with path.open("rb") as f:
            data = f.read(limit + 1)
    except FileNotFoundError:
        raise ConfigFileError(f"config: file {path} not found") from None
    except IsADirectoryError:
        raise ConfigFileError(f"config: {path} is a directory, not a YAML file") from None
    except OSError as e:
        raise ConfigFileError(f"config: cannot read {path} ({e.strerror or e})") from None
    if len(data) > limit:
        raise ConfigFileError(f"config: {path} is larger than {limit // 1024} KiB: not a config file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ConfigFileError(f"config: {path} is not UTF-8 text (byte {e.start}: {data[e.start:e.start + 1]!r})"
                              ) from None


def read_config_file(path: Path | str, limit: int = MAX_CONFIG_BYTES) -> Any:
    """Config file ``path`` parsed strictly (size, UTF-8, no aliases, no duplicate keys)."""
    return load_yaml(read_config_text(path, limit), str(path))


def read_config_mapping(path: Path | str, limit: int = MAX_CONFIG_BYTES) -> dict[Any, Any]:
    """Config file ``path`` parsed strictly; it must hold a mapping.

    Keys at the top level, as Snakemake's ``--configfile`` and ``edqd run --config`` need.
    """
    cfg = read_config_file(path, limit)
    if not isinstance(cfg, dict):
        raise ConfigFileError(f"config: {path} must hold a mapping, got {type(cfg).__name__}")
    return cfg
