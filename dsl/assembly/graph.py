"""Connection graphs of seed 001, Section III.D: objects, connection points, connections and their symbols.

Shared by the vision pipeline (RGBD → symbols) and the simulation (symbols → robot placements).

* Objects are ``ObjectId(type, number)``; type 0 is a bar and type 1 a screw (Fig. 8's caption), written
  ``p.q``. A bar's connection points are its holes, numbered from the ends inward: 0 is the end hole at
  negative local x, 1 the end hole at positive x, then the next pair inward, the centre hole last (the kit's
  one canonical numbering, `grammars/kit.json`); a screw has the single point 0. Fig. 8's triangle is then
  three 3-hole bars joined at their end holes 0 and 1.
* A connection joins a screw's point to a bar's hole and is written ``p.q-r→x.y-z`` (`format_symbol`,
  `parse_symbol`): ``1.0-0→0.0-0`` is screw 0 in hole 0 of bar 0.
* A `ConnectionGraph` is a value: the objects with their kinds and a set of connections. Its Section III.D
  form (object nodes, connection-point nodes, object–point edges and connection edges) is `graph_nodes` /
  `graph_edges` / `to_networkx`.
* `renumber` numbers objects in the order they join the assembly and reverses bars (they are symmetric end to
  end) so that each bar's first non-central connection uses its lower-numbered end; `same_assembly` compares
  graphs up to that renumbering.

Example::

    >>> c = parse_symbol("1.0-0→0.0-0")
    >>> (c.source.obj, c.target.point, format_symbol(c))
    (ObjectId(type=1, number=0), 0, '1.0-0→0.0-0')
"""

import re
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from dsl.core import MgError, Span, error
from dsl.assembly.kit import BAR, E_CONNECTION, E_SYMBOL, SCREW, SCREW_KIND, TYPE_NAMES, Kit

# ----------------------------------------------------------------------------------------------- symbols


@dataclass(frozen=True, order=True)
class ObjectId:
    """``p.q``: object type p (0 bar, 1 screw) and its number q among objects of that type."""

    type: int
    number: int

    def __str__(self) -> str:
        return f"{self.type}.{self.number}"


@dataclass(frozen=True, order=True)
class PointRef:
    """``p.q-r``: connection point r of object p.q."""

    obj: ObjectId
    point: int

    def __str__(self) -> str:
        return f"{self.obj}-{self.point}"


@dataclass(frozen=True, order=True)
class Connection:
    """One connection symbol ``p.q-r→x.y-z``: the screw point `source` into the bar hole `target`."""

    source: PointRef
    target: PointRef

    def __str__(self) -> str:
        return format_symbol(self)

    @property
    def screw(self) -> ObjectId:
        return self.source.obj

    @property
    def bar(self) -> ObjectId:
        return self.target.obj


ARROW = "→"
_SYMBOL = re.compile(r"\s*(\d+)\.(\d+)-(\d+)\s*(?:→|->)\s*(\d+)\.(\d+)-(\d+)\s*\Z")


def format_symbol(c: Connection) -> str:
    return f"{c.source}{ARROW}{c.target}"


def parse_symbol(text: str, span: Span | None = None) -> Connection:
    """``"1.0-0→0.0-0"`` (or with ``->``) → `Connection`; anything else is an `MgError` at `span`."""
    m = _SYMBOL.match(text)
    if not m:
        raise MgError([error(E_SYMBOL, f"not a connection symbol {text!r}: expected p.q-r→x.y-z "
                             "(for example 1.0-0→0.0-0)", span or Span.unknown())])
    p, q, r, x, y, z = (int(g) for g in m.groups())
    for t in (p, x):
        if t not in TYPE_NAMES:
            raise MgError([error(E_SYMBOL, f"unknown object type {t} in {text!r}: 0 is a bar, 1 a screw",
                                 span or Span.unknown())])
    return Connection(PointRef(ObjectId(p, q), r), PointRef(ObjectId(x, y), z))


_TOKEN = re.compile(r'"([^"]*)"|(\S+)')


def parse_symbols(text: str, path: str = "<string>") -> tuple[Connection, ...]:
    """Every symbol of a demonstration: quoted or bare, whitespace separated, ``#`` comments ignored.

    Errors carry the symbol's line and column. Used for `mgc vision synth SEQUENCE.txt`.
    """
    out: list[Connection] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        body = line.split("#", 1)[0]
        for m in _TOKEN.finditer(body):
            token = m.group(1) if m.group(1) is not None else m.group(2)
            col = len(body[:m.start()]) + 1
            out.append(parse_symbol(token, Span(path, lineno, col, lineno, col + len(m.group(0)))))
    return tuple(out)


# ----------------------------------------------------------------------------------------------- graphs


@dataclass(frozen=True)
class ConnectionGraph:
    """The assembly's connection graph (Section III.D) as a value.

    `objects` pairs every object with its kind name (a bar kind of the kit, or ``"screw"``), sorted;
    `connections` is the set of screw→hole connections made.
    """

    objects: tuple[tuple[ObjectId, str], ...] = ()
    connections: frozenset[Connection] = frozenset()

    def kind(self, obj: ObjectId) -> str:
        for o, k in self.objects:
            if o == obj:
                return k
        raise KeyError(str(obj))

    @property
    def kinds(self) -> dict[ObjectId, str]:
        return dict(self.objects)

    def to_json(self) -> dict:
        return {"objects": [{"id": str(o), "kind": k} for o, k in self.objects],
                "connections": [format_symbol(c) for c in sorted(self.connections)]}


def validate_connection(c: Connection, kinds: Mapping[ObjectId, str], kit: Kit,
                        span: Span | None = None) -> None:
    """Raise `MgError` unless `c` joins a screw's point 0 to an existing hole of a bar."""
    where = span or Span.unknown()
    if c.source.obj.type != SCREW or c.target.obj.type != BAR:
        raise MgError([error(E_CONNECTION, f"{c}: a connection joins a screw (type 1) to a bar (type 0)",
                             where)])
    if c.source.point != 0:
        raise MgError([error(E_CONNECTION, f"{c}: a screw has one connection point, 0", where)])
    n = len(kit.bar(kinds.get(c.target.obj, kit.default_bar)).holes)
    if not 0 <= c.target.point < n:
        raise MgError([error(E_CONNECTION, f"{c}: bar {c.target.obj} has holes 0..{n - 1}", where)])


def graph_from_symbols(symbols: Iterable[Connection | str], kit: Kit,
                       kinds: Mapping[ObjectId, str] | None = None) -> ConnectionGraph:
    """The graph after making every connection; bars default to the kit's `default_bar` kind."""
    kinds = dict(kinds or {})
    conns: set[Connection] = set()
    taken: dict[PointRef, Connection] = {}
    for s in symbols:
        c = parse_symbol(s) if isinstance(s, str) else s
        validate_connection(c, kinds, kit)
        if c.target in taken and taken[c.target].source != c.source:
            raise MgError(f"{c}: hole {c.target} already holds screw {taken[c.target].source.obj}",
                          code=E_CONNECTION)
        taken[c.target] = c
        conns.add(c)
        for o in (c.source.obj, c.target.obj):
            kinds.setdefault(o, SCREW_KIND if o.type == SCREW else kit.default_bar)
    return ConnectionGraph(tuple(sorted(kinds.items())), frozenset(conns))


@dataclass(frozen=True)
class GraphDiff:
    added: tuple[Connection, ...]
    removed: tuple[Connection, ...]


def graph_diff(before: ConnectionGraph, after: ConnectionGraph) -> GraphDiff:
    """Connections made and undone between two graphs over the same object identities."""
    return GraphDiff(tuple(sorted(after.connections - before.connections)),
                     tuple(sorted(before.connections - after.connections)))


def diff_symbols(before: ConnectionGraph, after: ConnectionGraph) -> tuple[str, ...]:
    """The symbols of Section IV.D for one change of the graph: one per connection made."""
    return tuple(format_symbol(c) for c in graph_diff(before, after).added)


def graph_nodes(g: ConnectionGraph, kit: Kit) -> list[tuple]:
    """Section III.D nodes: ``("object", o)`` for each object and ``("point", o, r)`` for its points."""
    out: list[tuple] = []
    for o, k in g.objects:
        out.append(("object", o))
        out.extend(("point", o, r) for r in range(kit.points(o, k if o.type == BAR else None)))
    return out


def graph_edges(g: ConnectionGraph, kit: Kit) -> list[tuple[tuple, tuple, str]]:
    """Section III.D edges: object–point (``"has"``) and point–point connection edges (``"connection"``)."""
    out = [(("object", n[1]), n, "has") for n in graph_nodes(g, kit) if n[0] == "point"]
    for c in sorted(g.connections):
        out.append((("point", c.source.obj, c.source.point), ("point", c.target.obj, c.target.point),
                    "connection"))
    return out


def to_networkx(g: ConnectionGraph, kit: Kit, symmetric: bool = False):
    """The graph as a `networkx.Graph` with ``label`` attributes on nodes and edges.

    With `symmetric`, a hole is labelled by its distance from the bar's centre and consecutive holes are
    linked, so isomorphisms may turn a bar end for end but not scramble its holes.
    """
    import networkx as nx

    kinds = g.kinds
    graph = nx.Graph()
    for n in graph_nodes(g, kit):
        o = n[1]
        k = kinds[o]
        if n[0] == "object":
            graph.add_node(n, label=("object", o.type, k))
        else:
            r = n[2]
            if symmetric and o.type == BAR:
                r = min(r, kit.bar(k).mirror(r))
            graph.add_node(n, label=("point", o.type, k, r))
    for a, b, label in graph_edges(g, kit):
        graph.add_edge(a, b, label=label)
    if symmetric:
        for o, k in g.objects:
            if o.type == BAR:
                order = kit.bar(k).along()
                for r, t in zip(order, order[1:]):
                    graph.add_edge(("point", o, r), ("point", o, t), label="next")
    return graph


def same_assembly(a: ConnectionGraph, b: ConnectionGraph, kit: Kit) -> bool:
    """Equality up to renumbering identical objects and turning bars end for end."""
    import networkx as nx
    from networkx.algorithms.isomorphism import categorical_edge_match, categorical_node_match

    if sorted(k for _, k in a.objects) != sorted(k for _, k in b.objects):
        return False
    if len(a.connections) != len(b.connections):
        return False
    return nx.is_isomorphic(to_networkx(a, kit, True), to_networkx(b, kit, True),
                            node_match=categorical_node_match("label", None),
                            edge_match=categorical_edge_match("label", None))


# ----------------------------------------------------------------------------------------------- renumbering


@dataclass(frozen=True)
class Renumbering:
    """The result of `renumber`: the canonical symbols, the object map (old → new) and the reversed bars."""

    symbols: tuple[Connection, ...]
    objects: Mapping[ObjectId, ObjectId]
    reversed_bars: frozenset[ObjectId]


def renumber(connections: Sequence[Connection | str], kit: Kit,
             kinds: Mapping[ObjectId, str] | None = None) -> Renumbering:
    """Number objects of each type in the order they join (Section IV.D) and fix each bar's direction.

    Within a symbol the screw is numbered before the bar. A bar is turned end for end when its first
    connection at a non-central hole uses the higher-numbered end, so a bar seen from either side gives
    the same string. Kinds (for the number of holes) default to the kit's `default_bar`.
    """
    conns = [parse_symbol(c) if isinstance(c, str) else c for c in connections]
    kinds = dict(kinds or {})
    mapping: dict[ObjectId, ObjectId] = {}
    counters: dict[int, int] = {}
    for c in conns:
        for o in (c.source.obj, c.target.obj):
            if o not in mapping:
                mapping[o] = ObjectId(o.type, counters.get(o.type, 0))
                counters[o.type] = counters.get(o.type, 0) + 1
    flip: dict[ObjectId, bool] = {}
    for c in conns:
        bar = c.target.obj
        if bar.type != BAR or bar in flip:
            continue
        kind = kit.bar(kinds.get(bar, kit.default_bar))
        mirror = kind.mirror(c.target.point)
        if mirror != c.target.point:
            flip[bar] = c.target.point > mirror

    def point(p: PointRef) -> PointRef:
        r = p.point
        if flip.get(p.obj):
            r = kit.bar(kinds.get(p.obj, kit.default_bar)).mirror(r)
        return PointRef(mapping[p.obj], r)

    out = tuple(Connection(point(c.source), point(c.target)) for c in conns)
    return Renumbering(out, mapping, frozenset(mapping[o] for o, f in flip.items() if f))


def canonical_symbols(connections: Sequence[Connection | str], kit: Kit,
                      kinds: Mapping[ObjectId, str] | None = None) -> tuple[str, ...]:
    """`renumber` as strings: the form in which demonstrations are compared."""
    return tuple(format_symbol(c) for c in renumber(connections, kit, kinds).symbols)
