"""What one observation's step keeps of the groups' changes (`explain._placings`), and what the recognizer keeps
of them from one observation to the next (docs/recognition.md, "Packing")."""
from __future__ import annotations

import math

from dsl.core import LimitExceeded


class Recipes:
    """How groups change, kept from one observation to the next (`StepMemo`): per (group key, order of the
    roots, observed action and arguments, choice) the changes found (`_Recipe`), and the (group key, action,
    arguments, choice) with none.

    Neither depends on which observation it is: the observation is always the latest, its index above every
    index of the group, so consuming, filling and the group keys after compare the same ranks; open parameters
    are renamed in the keys; and the choices of an action on given arguments are the lexicon's entries for it
    bound by `bind`, in the lexicon's order. So the recipe found once for a group key is the recipe of every
    later observation of the same action on the same objects, for every group with that key and order."""

    __slots__ = ("recipes", "dead")

    def __init__(self) -> None:
        self.recipes: dict[tuple, list] = {}
        self.dead: set[tuple] = set()


class StepMemo:
    """What one observation's step has found, for every explanation it extends (`_placings`): per group object
    and choice its placings (kept with the group itself: an id is unique only while its object lives), per
    (group key, order of the roots, choice) how they were made (`_Recipe`), the (group key, choice) pairs with
    none, and the leaf each choice without leftward arguments makes. The recipes and the pairs with none are
    `lasting`'s when given (`Recipes`: kept from one observation to the next; the choices must then be the
    lexicon's entries bound by `bind`, as the recognizer makes them), else the step's own. `limited` counts
    the changes dropped this step for a group past `instances.MAX_INSTANCE_ROOTS` (`within`)."""

    __slots__ = ("placings", "recipes", "dead", "leaves", "limited")

    def __init__(self, lasting: Recipes | None = None) -> None:
        self.placings: dict[tuple[int, int, int], tuple] = {}
        self.recipes: dict[tuple, list] = {} if lasting is None else lasting.recipes
        self.dead: set[tuple] = set() if lasting is None else lasting.dead
        self.leaves: dict[tuple[int, int], object] = {}
        self.limited = 0

    def keep(self, shape: tuple, recipes: list, dead: tuple, before: int) -> bool:
        """Keep a group's search (`explain._placings`: its `recipes` for `shape`, or `dead` when it found none,
        then False) for later observations — unless the bound dropped one of its placings (`limited` has
        grown since `before`): then it is this step's only, so that each observation meeting it says so."""
        if self.limited != before:
            return True
        self.recipes[shape] = recipes
        if not recipes:
            self.dead.add(dead)
            return False
        return True


def within(weigh, roots: tuple, joined: int | None, memo: StepMemo) -> tuple:
    """`weigh(roots, joined)` (key, log weight, key number), or no goal instance (log weight −inf) when the
    group has more roots than the analysis takes (`LimitExceeded`), counted in `memo.limited`: that placing
    alone is dropped, and the search goes on. The first placing tried, the leaf joining the group as a root
    of its own, is often past the bound where filling a waiting root leaves fewer roots (a right recursion
    leaves one waiting root per level): the search used to stop there, so the fill that closes the chain was
    never tried (docs/recognition.md, "Beam")."""
    try:
        return weigh(roots, joined)
    except LimitExceeded:
        memo.limited += 1
        return None, -math.inf, 0
