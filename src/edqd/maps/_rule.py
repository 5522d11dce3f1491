"""The elite rule: when a candidate replaces a cell's elite, fixed once per map from the config (Q3-Q5).

The authors' insert and merge rank entries by fitness with an epsilon and break ties by a position
value (authors-code §11, §12); the paper's reading differs in each (quirks Q3, Q4, Q5). pyribs fixes
such thresholds in its archive's constructor, not at every ``add``; likewise a :class:`LocalMaps`
carries its :class:`EliteRule`, built once from the run's ``evo`` config, and every insert, merge and
swarm-map of that map applies it. The Numba kernels take the rule's numbers as one :class:`KernelRule`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

__all__ = [
    "AUTHORS_RULE",
    "TIE_BREAK_MODES",
    "TIE_CELL_CENTRE",
    "TIE_MISSCALED",
    "EliteRule",
    "KernelRule",
    "tie_mode_code",
]

TIE_MISSCALED = 0
"""Tie-break as the authors' code computes it: distance to the nearest multiple of 1/14 (Q3)."""
TIE_CELL_CENTRE = 1
"""Tie-break as the paper says: distance to the cell centre floor(p) + 0.5 (Q3)."""
TIE_BREAK_MODES: dict[str, int] = {"misscaled": TIE_MISSCALED, "cell_centre": TIE_CELL_CENTRE}
"""Config name of the ``tie_break`` switch (Q3) -> the integer code the kernels take."""


def tie_mode_code(name: str) -> int:
    """Return the kernel code of a ``tie_break`` config value (quirk Q3).

    Raises:
        ValueError: ``name`` is not a key of :data:`TIE_BREAK_MODES`.
    """
    if name not in TIE_BREAK_MODES:
        raise ValueError(f"tie_break must be one of {sorted(TIE_BREAK_MODES)}, got {name!r}")
    return TIE_BREAK_MODES[name]


class KernelRule(NamedTuple):
    """The numbers of one comparison of a candidate with a cell's occupant, as the Numba kernels read them.

    A NamedTuple of scalars, so that Numba passes it by value (as ``edqd.sim``'s ``Params``); made by
    :meth:`EliteRule.insert_kernel_rule` or :meth:`EliteRule.merge_kernel_rule`.
    """

    eps: float  # a candidate within eps of the occupant's fitness may win on the tie-break (Q4, Q5)
    tie_break: bool  # whether (near) ties are broken by the tie-break at all; otherwise the occupant stays
    tie_mode: int  # TIE_MISSCALED or TIE_CELL_CENTRE (Q3)


@dataclass(frozen=True, slots=True)
class EliteRule:
    """Which entry a cell keeps, for the insert (authors-code §11) and the merge (§12).

    Attributes:
        insert_eps: insert epsilon (>= 0): a candidate within it of the occupant wins on a strictly
            smaller tie-break, one more than it better always wins (``evo.insert_fit_epsilon``, Q4).
        merge_eps: merge epsilon (>= 0), the same for a merged entry (``evo.merge_fit_epsilon``, Q5).
        merge_tie_break: whether the merge breaks (near) ties by the tie-break at all
            (``evo.merge_tie_break``, Q5); without it a tie keeps the target.
        tie_mode: ``TIE_MISSCALED`` (authors) or ``TIE_CELL_CENTRE`` (paper), ``evo.tie_break`` (Q3).
    """

    insert_eps: float = 1.0
    merge_eps: float = 0.0
    merge_tie_break: bool = True
    tie_mode: int = TIE_MISSCALED

    def __post_init__(self) -> None:
        """Refuse a rule the kernels cannot apply, naming the field."""
        if not self.insert_eps >= 0:
            raise ValueError(f"insert_eps must be >= 0, got {self.insert_eps}")
        if not self.merge_eps >= 0:
            raise ValueError(f"merge_eps must be >= 0, got {self.merge_eps}")
        if self.tie_mode not in TIE_BREAK_MODES.values():
            raise ValueError(f"tie_mode must be one of {sorted(TIE_BREAK_MODES.values())}, got {self.tie_mode}")

    def insert_kernel_rule(self) -> KernelRule:
        """The insert's numbers (authors-code §11): ``insert_eps``; an insert always breaks ties."""
        return KernelRule(float(self.insert_eps), True, int(self.tie_mode))

    def merge_kernel_rule(self) -> KernelRule:
        """The merge's numbers (authors-code §12): ``merge_eps`` and ``merge_tie_break``."""
        return KernelRule(float(self.merge_eps), bool(self.merge_tie_break), int(self.tie_mode))

    @classmethod
    def from_config(cls, evo: Mapping[str, Any] | Any) -> EliteRule:
        """The rule of an ``evo`` config: an ``EvoConfig`` or its dict (e.g. a run record's ``config["evo"]``).

        Keys the dict lacks take the authors' values (the defaults of :class:`EliteRule`).
        """
        get = evo.get if isinstance(evo, Mapping) else lambda k, d: getattr(evo, k, d)
        base = cls()
        tie = get("tie_break", None)
        return cls(
            insert_eps=float(get("insert_fit_epsilon", base.insert_eps)),
            merge_eps=float(get("merge_fit_epsilon", base.merge_eps)),
            merge_tie_break=bool(get("merge_tie_break", base.merge_tie_break)),
            tie_mode=base.tie_mode if tie is None else tie_mode_code(tie),
        )


AUTHORS_RULE = EliteRule()
"""The authors' rule (authors-code §11-12): insert epsilon 1, merge strict with the mis-scaled tie-break."""
