"""Which observations can come next to a group (`instances.InstanceInfo.follow`), as the recognizer asks it
(`recognizer.Recognizer._admits`, `explain.extend`): per action name, the parameters and the category made
of each next action, and the categories a ground action can make there (docs/recognition.md, "Which groups an
observation is tried with")."""
from __future__ import annotations


def by_action(follow: frozenset[tuple[str, tuple[str, ...], str | None]]
              ) -> dict[str, tuple[tuple[tuple[str, ...], str | None], ...]]:
    """`follow` per action name: (parameters, name of the category made) of each of its next actions."""
    out: dict[str, list[tuple[tuple[str, ...], str | None]]] = {}
    for name, params, made in follow:
        out.setdefault(name, []).append((params, made))
    return {name: tuple(v) for name, v in out.items()}


def continuing(follow: tuple[tuple[tuple[str, ...], str | None], ...], args: tuple[str, ...]) -> frozenset[str | None]:
    """The names of the categories an action on `args` can make as one of `follow` (`by_action`'s for its name:
    variables ``?…`` stand for any object, a repeated one for the same object; None: any category); empty
    when it is none of them.

    >>> sorted(continuing(by_action(frozenset({("drop", ("?_0", "shot1"), "D"), ("drop", ("?_0", "?_1"), "E")}))
    ...                   ["drop"], ("left", "shot1")))
    ['D', 'E']
    >>> continuing(((("?_0", "?_0"), "D"),), ("left", "shot1"))
    frozenset()
    """
    out = set()
    for params, made in follow:
        if len(params) != len(args) or made in out:
            continue
        bound: dict[str, str] = {}
        for p, a in zip(params, args):
            if (bound.setdefault(p, a) if p[0] == "?" else p) != a:
                break
        else:
            out.add(made)
    return frozenset(out)
