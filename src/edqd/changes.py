"""The battery's named changes of the world (issue 12): what each does to an arena, and which map cells it favours.

Kept free of the simulator (``apply`` calls the Swarm's methods it is given), so that the workflow and the
analysis read the changes' names and expectations without importing Numba. The experiment: edqd.battery.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np


class Swarm(Protocol):
    """What a change uses of edqd.sim.Swarm (not imported: the analysis steps must not load the simulator)."""

    config: Any

    def remove_token_group(self, group: int, move_to_other: bool = False) -> int: ...
    def set_token_rules(self, token_values: tuple[float, float] | None = None,
                        token_min_radius: float | None = None, distance_value: float | None = None) -> None: ...
    def respawn_tokens(self) -> int: ...
    def retire_tokens(self, keep: tuple[int, int]) -> int: ...

GROUP_NAMES = ("green", "red")  # token group 0 is displayed green, group 1 red
KINDS = ("vanish", "vanish_replace", "poison", "relocate", "scarcity", "neutral", "relocate_distance")
"""The named changes, in report order."""
COLOURED = ("vanish", "vanish_replace", "poison", "neutral")
"""The changes that act on one colour: each is run in both directions (``poison-green``, ``poison-red``)."""
DEFAULTS = {"poison_value": -1.0, "relocate_min_radius": 0.7, "scarcity_counts": [30, 30],
            "relocate_distance_value": 10.0}
"""The changes' parameters when the battery's settings leave them out (config.yaml's values)."""


@dataclass(frozen=True)
class Change:
    """One named change of the world and its parameters; ``name`` is its id in paths and tables."""

    kind: str
    group: int | None = None  # the colour that vanishes or is poisoned (0 green, 1 red); None for the others
    poison_value: float = -1.0  # fitness per token of ``group`` after ``poison``
    min_radius: float = 0.7  # ``relocate``: tokens only beyond this fraction of the arena's radius
    counts: tuple[int, int] = (30, 30)  # ``scarcity``: tokens kept per colour
    distance_value: float = 10.0  # ``relocate_distance``: fitness per arena radius of the maximum distance

    def __post_init__(self) -> None:
        """Refuse a change that cannot be made, naming the config field, the value and what is allowed."""
        if self.kind not in KINDS:
            raise ValueError(f"battery.changes: got {self.kind!r}, allowed: {list(KINDS)}")
        if (self.kind in COLOURED) != (self.group in (0, 1)):
            raise ValueError(f"change {self.kind}: group {self.group!r}: allowed: "
                             + ("0 or 1" if self.kind in COLOURED else "None (it acts on both colours)"))
        v = self.poison_value
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v >= 0:
            raise ValueError(f"battery.poison_value: got {v!r}, allowed: a finite number < 0 (fitness per token)")
        r = self.min_radius
        if isinstance(r, bool) or not isinstance(r, int | float) or not 0 < r < 1:
            raise ValueError(f"battery.relocate_min_radius: got {r!r}, allowed: a fraction of the arena's radius "
                             "in (0, 1)")
        d = self.distance_value
        if isinstance(d, bool) or not isinstance(d, int | float) or not math.isfinite(d) or not 0 < d <= 1e6:
            raise ValueError(f"battery.relocate_distance_value: got {d!r}, allowed: a number in (0, 1e6] (fitness "
                             "per arena radius of the maximum distance from the start)")
        c = self.counts
        if (not isinstance(c, list | tuple) or len(c) != 2
                or any(isinstance(k, bool) or not isinstance(k, int) or k < 0 for k in c)):
            raise ValueError(f"battery.scarcity_counts: got {c!r}, allowed: two integers >= 0 (tokens per colour)")
        object.__setattr__(self, "counts", (int(c[0]), int(c[1])))

    @property
    def name(self) -> str:
        """The change's name in the config and the results' paths, e.g. ``poison-green``, ``relocate``."""
        return self.kind if self.group is None else f"{self.kind}-{GROUP_NAMES[self.group]}"

    def params(self) -> dict[str, object]:
        """What the change ran with, for experiment.json and the report."""
        p: dict[str, object] = {"kind": self.kind}
        if self.group is not None:
            p["colour"] = GROUP_NAMES[self.group]
        if self.kind == "poison":
            p["poison_value"] = self.poison_value
        elif self.kind in ("relocate", "relocate_distance"):
            p["min_radius"] = self.min_radius
            if self.kind == "relocate_distance":
                p["distance_value"] = self.distance_value
        elif self.kind == "scarcity":
            p["counts"] = list(self.counts)
        elif self.kind == "neutral":
            p["token_value"] = 0.0
        return p

    def check(self, token_counts: Sequence[int]) -> None:
        """What depends on the world: scarcity keeps at most the tokens there are (ValueError naming the field)."""
        if self.kind == "scarcity" and any(k > n for k, n in zip(self.counts, token_counts, strict=True)):
            raise ValueError(f"battery.scarcity_counts: got {list(self.counts)}, allowed: at most sim.token_counts "
                             f"({list(token_counts)}) per colour")

    def apply(self, swarm: Swarm) -> str:
        """Change ``swarm``'s world now; returns what happened, for the log."""
        g = self.group
        if self.kind in ("vanish", "vanish_replace"):
            n = swarm.remove_token_group(g, self.kind == "vanish_replace")
            return f"{n} {GROUP_NAMES[g]} tokens vanish" + (" (their count respawns as the other colour)"
                                                            if self.kind == "vanish_replace" else "")
        if self.kind in ("poison", "neutral"):
            values = [1.0, 1.0]
            values[g] = float(self.poison_value) if self.kind == "poison" else 0.0
            swarm.set_token_rules(token_values=(values[0], values[1]))
            return f"a {GROUP_NAMES[g]} token is now worth {values[g]:g}"
        if self.kind in ("relocate", "relocate_distance"):
            far = self.kind == "relocate_distance"
            swarm.set_token_rules(token_min_radius=float(self.min_radius),
                                  distance_value=float(self.distance_value) if far else None)
            n = swarm.respawn_tokens()
            return (f"{n} tokens respawn beyond {self.min_radius:g} of the arena's radius, as every later one"
                    + (f"; an arena radius travelled is worth {self.distance_value:g}" if far else ""))
        self.check(swarm.config.token_counts)
        n = swarm.retire_tokens(self.counts)
        return f"{n} tokens vanish: {self.counts[0]} + {self.counts[1]} stay"

    def batch_seed(self, seed: int, batch: int) -> int:
        """The arena of one library batch: for vanish the former robustness experiment's (same bytes), else its own."""
        if self.kind in ("vanish", "vanish_replace"):  # tests/test_battery.py pins these seeds
            return int(np.random.SeedSequence((seed, 0x11B, int(self.group), batch)).generate_state(1)[0])
        key = (seed, 0x11B, 0xBA7, KINDS.index(self.kind), -1 if self.group is None else self.group, batch)
        return int(np.random.SeedSequence([k % 2**32 for k in key]).generate_state(1)[0])

    def expected_cells(self, n_bins: int) -> np.ndarray | None:
        """The map's cells whose genomes should suit the changed world, or None (scarcity: no axis is favoured).

        A boolean (n_bins, n_bins) mask: rows the token ratio of green, columns the distance.

        Colour changes: the half of the ratio axis of the colour that stays good (the middle bin excluded);
        relocate: the far half of the distance axis (the middle bin excluded).
        """
        mid = n_bins // 2
        mask = np.zeros((n_bins, n_bins), bool)
        if self.kind in COLOURED:
            if self.group == 0:  # green is bad: low green ratio, the red specialists
                mask[:mid, :] = True
            else:
                mask[mid + 1:, :] = True
            return mask
        if self.kind in ("relocate", "relocate_distance"):
            mask[:, mid + 1:] = True
            return mask
        return None

    def expectation(self) -> str:
        """The expected cells in words."""
        if self.kind in COLOURED:
            good = GROUP_NAMES[1 - int(self.group)]
            return f"cells that collected mostly {good} tokens"
        if self.kind in ("relocate", "relocate_distance"):
            return "cells of the far half of the distance axis"
        return "none (a control)"


def battery_changes(settings: Mapping[str, object]) -> list[Change]:
    """The changes of the battery's settings (``changes``, ``colours`` and the parameters), in order.

    Raises ValueError naming the field, the value and what is allowed.
    """
    kinds = settings.get("changes", list(KINDS))
    if not isinstance(kinds, list | tuple) or not kinds or len(set(map(str, kinds))) != len(kinds):
        raise ValueError(f"battery.changes: got {kinds!r}, allowed: a list of distinct names of {list(KINDS)}")
    colours = settings.get("colours", list(GROUP_NAMES))
    if (not isinstance(colours, list | tuple) or not colours or any(c not in GROUP_NAMES for c in colours)
            or len(set(colours)) != len(colours)):
        raise ValueError(f"battery.colours: got {colours!r}, allowed: distinct names of {list(GROUP_NAMES)}")
    params = {k: settings.get(k, v) for k, v in DEFAULTS.items()}
    counts = params["scarcity_counts"]
    out = []
    for kind in kinds:
        if kind not in KINDS:
            raise ValueError(f"battery.changes: got {kind!r}, allowed: {list(KINDS)}")
        groups = [GROUP_NAMES.index(c) for c in colours] if kind in COLOURED else [None]
        for g in groups:
            out.append(Change(kind, g, poison_value=params["poison_value"], min_radius=params["relocate_min_radius"],
                              counts=counts, distance_value=params["relocate_distance_value"]))
    return out


def change_named(name: str, settings: Mapping[str, object]) -> Change:
    """The change called ``name`` (e.g. ``poison-green``) with the battery's parameters."""
    changes = {c.name: c for c in battery_changes({**settings, "changes": list(KINDS),
                                                   "colours": list(GROUP_NAMES)})}
    if name not in changes:
        raise ValueError(f"--change: got {name!r}, allowed: {sorted(changes)}")
    return changes[name]


__all__ = ["Change", "KINDS", "COLOURED", "DEFAULTS", "GROUP_NAMES", "battery_changes", "change_named"]
