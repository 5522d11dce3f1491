"""Changed worlds: tokens that vanish, turn into the other colour, move into a ring, or lose their value.

The robustness experiment (the paper's "future proof" swarm) and the battery change a running arena through these
methods of ``Swarm``. They leave the state's shapes alone, and keep the grid's invariants (a vanished token leaves
every query: ``grid_remove``, then ``grid_compact``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from edqd.sim._config import SimConfig
from edqd.sim._grid import Grid, grid_compact, grid_remove
from edqd.sim._params import Params, kernel_params
from edqd.sim._sensing import HIT_TOKEN0


class WorldChanges:
    """The methods of ``Swarm`` that change its world's rules or tokens while it runs."""

    config: SimConfig
    prm: Params
    otype: np.ndarray
    state: Any  # SimState
    grid: Callable[[], Grid]  # Swarm.grid

    def remove_token_group(self, group: int, move_to_other: bool = False) -> int:
        """A changed world: every token of ``group`` vanishes now and never respawns.

        With ``move_to_other`` the vanished tokens come back as the other colour instead, placed by the
        usual respawn rule at the next token step, so the total stays the same. Returns how many tokens
        were removed (or moved). Used by the robustness experiment (the paper's "future proof" swarm).
        """
        if group not in (0, 1):
            raise ValueError(f"group: got {group!r}, allowed: 0 or 1")
        st, n, grid = self.state, self.config.n_robots, self.grid()
        ids = np.flatnonzero(st.tgroup == group)
        for t in ids:
            if st.tvis[t]:
                grid_remove(n + int(t), grid)
            st.tvis[t] = False
            st.tpending[t] = move_to_other  # a retired token is neither visible nor pending: never placed again
            if move_to_other:
                st.tgroup[t] = 1 - group
                self.otype[n + t] = HIT_TOKEN0 + (1 - group)
        grid_compact(grid)  # the vanished tokens' slots leave the cells (queries would read them)
        # a ground reading of a vanished token must not count it later
        st.ground[np.isin(st.ground, ids)] = -1
        return len(ids)

    def retire_tokens(self, keep: tuple[int, int]) -> int:
        """A scarcer world: only the first ``keep[g]`` tokens (by id) of each group stay; the rest vanish for good.

        Returns how many tokens were retired. Used by the battery's ``scarcity`` (edqd.battery).
        """
        st, n = self.state, self.config.n_robots
        if len(keep) != 2 or any(isinstance(k, bool) or not isinstance(k, int | np.integer) or k < 0 for k in keep):
            raise ValueError(f"keep: got {keep!r}, allowed: two integers >= 0 (tokens kept per group)")
        gone = [int(t) for g in (0, 1) for t in np.flatnonzero(st.tgroup == g)[int(keep[g]):]]
        grid = self.grid()
        for t in gone:
            if st.tvis[t]:
                grid_remove(n + t, grid)
            st.tvis[t] = False
            st.tpending[t] = False  # neither visible nor pending: never placed again
        grid_compact(grid)
        st.ground[np.isin(st.ground, gone)] = -1
        return len(gone)

    def set_token_rules(self, token_values: tuple[float, float] | None = None,
                        token_min_radius: float | None = None, distance_value: float | None = None) -> None:
        """Change the token rules of this arena from now on (the battery's ``poison`` and ``relocate``).

        Only rules that leave the state's shapes alone; the config is checked as any other (ConfigError).
        """
        kw: dict[str, object] = {}
        if token_values is not None:
            kw["token_values"] = tuple(token_values)
        if token_min_radius is not None:
            kw["token_min_radius"] = token_min_radius
        if distance_value is not None:  # the battery's relocate_distance
            kw["distance_value"] = float(distance_value)
        self.config = dataclasses.replace(self.config, **kw)
        self.prm = kernel_params(self.config)

    def respawn_tokens(self) -> int:
        """Every token in the arena vanishes now and respawns by the current rule at the next token step.

        After ``set_token_rules(token_min_radius=...)`` this moves every token into the ring at once (the
        battery's ``relocate``). Returns how many tokens were taken up.
        """
        st, n, grid = self.state, self.config.n_robots, self.grid()
        ids = np.flatnonzero(st.tvis)
        for t in ids:
            grid_remove(n + int(t), grid)
        st.tvis[ids] = False
        st.tpending[ids] = True
        st.ground[np.isin(st.ground, ids)] = -1  # the footprint is gone: standing on it counts nothing
        return len(ids)
