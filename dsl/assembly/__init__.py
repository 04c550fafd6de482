"""The assembly model of seed 001, Section III.D, shared by the vision pipeline (RGBD → symbols) and the
simulation (symbols → robot placements): the construction kit (`dsl.assembly.kit`), objects, connection
points and connection graphs with their symbols ``p.q-r→x.y-z`` (`dsl.assembly.graph`), and the planar layout
of a built graph (`dsl.assembly.layout`, Section VI.B in the corrected form).

    >>> c = parse_symbol("1.0-0→0.0-0")
    >>> (str(c.source.obj), c.target.point, format_symbol(c))
    ('1.0', 0, '1.0-0→0.0-0')

Public names:

- `ARROW`: the arrow of a connection symbol, ``→`` (``->`` is read too)
- `BAR`: object type 0: a bar (Fig. 8's caption)
- `bar_pose`: The pose of a bar from where its screws are
- `BarKind`: a kind of bar: length, width, thickness, hole offsets, colour
- `canonical_symbols`: `renumber`'s symbols as strings: the form in which demonstrations are compared
- `CLOSURE_TOLERANCE`: Largest distance (m) between two holes one screw joins for a loop to count as closed
- `Connection`: One connection symbol ``p.q-r→x.y-z``
- `ConnectionGraph`: The assembly's connection graph (Section III.D) as a value
- `diff_symbols`: The symbols of Section IV.D for one change of the graph
- `E_CONNECTION`: A connection the kit cannot make (wrong object types, hole out of range, hole already taken)
- `E_KIT`: A kit geometry file that is missing, not JSON, or lacks a field
- `E_LAYOUT`: A connection graph whose closed loops cannot be laid out flat
- `E_SYMBOL`: A connection symbol that is not of the form ``p.q-r→x.y-z``
- `format_symbol`: a `Connection` as its symbol ``p.q-r→x.y-z``
- `graph_diff`: Connections made and undone between two graphs over the same object identities
- `graph_edges`: the Section III.D edges of a graph (object–point and connection edges)
- `graph_from_symbols`: The graph after making every connection
- `graph_nodes`: the Section III.D nodes of a graph (objects and connection points)
- `GraphDiff`: the connections made and undone between two graphs
- `Kit`: The construction set's geometry, loaded from `grammars/kit.json` by `load_kit`
- `LAYOUT_ATTEMPTS`: Different start headings tried before the layout with the fewest conflicts is returned
- `layout_conflicts`: Why a layout would be misread
- `load_kit`: read a kit geometry file (the shipped one is ``grammars/kit.json``)
- `ObjectId`: ``p.q``: object type p and its number q among objects of that type
- `parse_symbol`: ``"1.0-0→0.0-0"`` (or with ``->``) → `Connection`
- `parse_symbols`: Every symbol of a demonstration
- `plan_layout`: Poses of every object of `graph` when it is fully built, with the first bar's frame at `origin`
- `point_position`: Where connection point `point` of an object at `pose` lies on the table
- `PointRef`: ``p.q-r``: connection point r of object p.q
- `Pose`: Planar pose of a part lying on the table
- `renumber`: Number objects of each type in the order they join (Section IV.D) and fix each bar's direction
- `Renumbering`: The result of `renumber`
- `RIGHT_ANGLE_WEIGHT`: Weight (metres of closure error per unit cosine) of the preference for right angles between joined bars
- `same_assembly`: Equality up to renumbering identical objects and turning bars end for end
- `SCREW`: object type 1: a screw
- `SCREW_KIND`: the kind name of every screw
- `ScrewKind`: A screw seen from above
- `to_networkx`: The graph as a `networkx.Graph` with ``label`` attributes on nodes and edges
- `TYPE_NAMES`: object type → its name (``bar``, ``screw``)
- `validate_connection`: Raise `MgError` unless `c` joins a screw's point 0 to an existing hole of a bar
"""
from __future__ import annotations

from .graph import (ARROW, canonical_symbols, Connection, ConnectionGraph, diff_symbols, format_symbol,
    graph_diff, graph_edges, graph_from_symbols, graph_nodes, GraphDiff, ObjectId, parse_symbol, parse_symbols,
    PointRef, renumber, Renumbering, same_assembly, to_networkx, validate_connection)
from .kit import (BAR, BarKind, E_CONNECTION, E_KIT, E_LAYOUT, E_SYMBOL, Kit, load_kit, SCREW, SCREW_KIND,
    ScrewKind, TYPE_NAMES)
from .layout import (bar_pose, CLOSURE_TOLERANCE, LAYOUT_ATTEMPTS, layout_conflicts, plan_layout, point_position,
    Pose, RIGHT_ANGLE_WEIGHT)

__all__ = [
    "ARROW", "BAR", "bar_pose", "BarKind", "canonical_symbols", "CLOSURE_TOLERANCE", "Connection",
    "ConnectionGraph", "diff_symbols", "E_CONNECTION", "E_KIT", "E_LAYOUT", "E_SYMBOL", "format_symbol",
    "graph_diff", "graph_edges", "graph_from_symbols", "graph_nodes", "GraphDiff", "Kit", "LAYOUT_ATTEMPTS",
    "layout_conflicts", "load_kit", "ObjectId", "parse_symbol", "parse_symbols", "plan_layout", "point_position",
    "PointRef", "Pose", "renumber", "Renumbering", "RIGHT_ANGLE_WEIGHT", "same_assembly", "SCREW", "SCREW_KIND",
    "ScrewKind", "to_networkx", "TYPE_NAMES", "validate_connection",
]
