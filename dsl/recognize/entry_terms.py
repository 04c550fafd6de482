"""The categories of derived entries as terms: their innermost result and leftward layers, renaming and
unification of their parameters, and their shape up to the names of their variables (`derivation` composes a
finished task's root entries with these)."""
from __future__ import annotations

from dataclasses import replace

from dsl.core import Atomic, Category, Functor, RecEntry, SetFunctor


def innermost(category: Category) -> Atomic:
    """The atomic result a category ends in: ``T(x)`` of ``(T(x)/S(x))\\A(x)``."""
    while isinstance(category, (Functor, SetFunctor)):
        category = category.result
    return category


def leftward(category: Category) -> tuple[Category, list[tuple[Category, ...]]]:
    r"""A category split into what its leftward layers wrap and those layers, innermost first (`build`
    puts them back).

    >>> core, layers = leftward(Functor(Functor(Functor(Atomic("T"), "/", Atomic("R")), "\\", Atomic("A")),
    ...                                  "\\", Atomic("B")))
    >>> str(core), [tuple(map(str, l)) for l in layers]
    ('T/R', [('A',), ('B',)])
    """
    layers: list[tuple[Category, ...]] = []
    while isinstance(category, (Functor, SetFunctor)) and category.direction == "\\":
        layers.append((category.argument,) if isinstance(category, Functor) else tuple(category.arguments))
        category = category.result
    return category, layers[::-1]


def replace_innermost(category: Category, new: Category) -> Category:
    """`category` with its innermost result replaced by `new` (the arguments kept, in place)."""
    if isinstance(category, Atomic):
        return new
    return replace(category, result=replace_innermost(category.result, new))


def rename(category: Category, mapping: dict[str, str]) -> Category:
    """`category` with every parameter renamed by `mapping` (names not in it kept)."""
    if not mapping:
        return category
    if isinstance(category, Atomic):
        return category._replace(params=tuple(mapping.get(p, p) for p in category.params))
    if isinstance(category, Functor):
        return replace(category, result=rename(category.result, mapping),
                       argument=rename(category.argument, mapping))
    return replace(category, result=rename(category.result, mapping),
                   arguments=tuple(rename(a, mapping) for a in category.arguments))


def atoms(category: Category) -> list[Atomic]:
    if isinstance(category, Atomic):
        return [category]
    if isinstance(category, Functor):
        return atoms(category.result) + atoms(category.argument)
    return atoms(category.result) + [a for x in category.arguments for a in atoms(x)]


def variables_of(category: Category, objects) -> set[str]:
    return {p for a in atoms(category) for p in a.params if p not in objects}


def unify(left: list[str], right: list[str], objects) -> dict[str, str] | None:
    """The most general unifier of two argument lists, as a map from every name to its class's
    representative (an object if the class has one, else the first of `right`'s variables in it, else
    `left`'s), or None when two objects meet.

    >>> unify(["a", "b"], ["x", "x"], {"o"}) == {"a": "x", "b": "x", "x": "x"}
    True
    >>> unify(["a", "o"], ["x", "p"], {"o", "p"}) is None
    True
    """
    parent: dict[str, str] = {}

    def find(v: str) -> str:
        while parent.get(v, v) != v:
            v = parent[v]
        return v

    rank = {v: (0 if v in objects else 1 if v in right else 2) for v in left + right}
    for a, b in zip(left, right):
        ra, rb = find(a), find(b)
        if ra == rb:
            continue
        if ra in objects and rb in objects:
            return None
        first, second = sorted((ra, rb), key=lambda v: rank[v])
        parent[second] = first
    return {v: find(v) for v in rank}


def shape(entry: RecEntry, objects) -> tuple:
    """An entry up to the names of its variables (renamed in order of appearance): two entries of one
    shape accept the same observations."""
    names: dict[str, str] = {}
    for p in entry.params:
        if p.name not in objects:
            names.setdefault(p.name, f"?{len(names)}")
    for a in atoms(entry.category):
        for p in a.params:
            if p not in objects:
                names.setdefault(p, f"?{len(names)}")
    return (entry.action, str(rename(entry.category, names)),
            tuple((names.get(p.name, p.name), p.type) for p in entry.params))


def build(result: Category, layers: list[tuple[Category, ...]]) -> Category:
    """`result` with `layers` as its leftward arguments, innermost (earliest) first; a layer of several is a set."""
    cat: Category = result
    for layer in layers:
        cat = Functor(cat, "\\", layer[0]) if len(layer) == 1 else SetFunctor(cat, "\\", tuple(layer))
    return cat
