"""What one observation's step keeps of the groups' changes (`explain._placings`), and what the recognizer keeps
of them from one observation to the next (docs/recognition.md, "Packing")."""
from __future__ import annotations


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
    lexicon's entries bound by `bind`, as the recognizer makes them), else the step's own. `limited` says
    whether some change was dropped this step for a group past `instances.MAX_INSTANCE_ROOTS` (the others of
    that group and choice are still found; a search that dropped one is kept for this step only)."""

    __slots__ = ("placings", "recipes", "dead", "leaves", "limited")

    def __init__(self, lasting: Recipes | None = None) -> None:
        self.placings: dict[tuple[int, int, int], tuple] = {}
        self.recipes: dict[tuple, list] = {} if lasting is None else lasting.recipes
        self.dead: set[tuple] = set() if lasting is None else lasting.dead
        self.leaves: dict[tuple[int, int], object] = {}
        self.limited = False
