"""Domain IR values for the HTN tests, built in Python (no .mg front end needed): the seed's pick-up
domain (Section V.B), an interleaving domain, a lifted multi-object domain and a recursive one; and, as `.mg`
text, a domain with every construct HDDL needs (`HDDL_CONSTRUCTS`)."""
from __future__ import annotations

from dsl.core.ir import (Affordance, Atom, Domain, Method, ObjectDecl, Operator, Param, PredicateDecl, Subtask,
                    TaskDecl, TypeDecl)
from dsl.core.network import TaskInstance, TaskNetwork


def A(pred: str, *args: str, neg: bool = False) -> Atom:
    return Atom(pred, tuple(args), neg)


def op(name: str, params: str, pre=(), add=(), delete=()) -> Operator:
    return Operator(name, _params(params), tuple(pre), tuple(add), tuple(delete))


def _params(text: str) -> tuple[Param, ...]:
    out = []
    for part in filter(None, (p.strip() for p in text.split(","))):
        name, type_name = (x.strip() for x in part.split(":"))
        out.append(Param(name, type_name))
    return tuple(out)


def method(name: str, task: str, head: str, params: str, subtasks: str, order: str = "", pre=()) -> Method:
    subs = []
    for part in filter(None, (p.strip() for p in subtasks.split(";"))):
        label, call = (x.strip() for x in part.split(":", 1))
        tname, _, rest = call.partition("(")
        args = tuple(a.strip() for a in rest.rstrip(")").split(",") if a.strip())
        subs.append(Subtask(label, tname.strip(), args))
    pairs = []
    for chain in filter(None, (c.strip() for c in order.split(","))):
        items = [x.strip() for x in chain.split("<")]
        pairs += list(zip(items, items[1:]))
    head_args = tuple(a.strip() for a in head.split(",") if a.strip())
    return Method(name, task, head_args, _params(params), tuple(pre), tuple(subs), tuple(pairs))


def network(*tasks: str, order: str = "") -> TaskNetwork:
    items = []
    for part in tasks:
        label, call = (x.strip() for x in part.split(":", 1))
        tname, _, rest = call.partition("(")
        items.append((label, TaskInstance(tname.strip(), tuple(a.strip() for a in rest.rstrip(")").split(",")
                                                                if a.strip()))))
    pairs = []
    for chain in filter(None, (c.strip() for c in order.split(","))):
        xs = [x.strip() for x in chain.split("<")]
        pairs += list(zip(xs, xs[1:]))
    return TaskNetwork.build(items, pairs)


def pick_up_domain(extra_objects=(), affordances=True) -> Domain:
    """Seed 000, Section V.B: Pick up = {Move to, Search} ≺ Grasp ≺ Lift up; Grasp = Reach out ≺ Close fingers."""
    return Domain(
        name="pick_up",
        types=(TypeDecl("object"), TypeDecl("block", "object"), TypeDecl("ball", "object"), TypeDecl("location")),
        objects=(ObjectDecl("block1", "block"), ObjectDecl("ground", "location")) + tuple(extra_objects),
        predicates=tuple(PredicateDecl(p, (Param("o", "object"),)) for p in
                         ("near", "located", "hand_at", "grasped", "lifted"))
        + (PredicateDecl("on", (Param("o", "object"), Param("l", "location"))),),
        init=(A("on", "block1", "ground"),),
        operators=(
            op("GO_TO", "o: object", pre=[A("near", "o", neg=True)], add=[A("near", "o")]),
            op("SEARCH", "o: object", pre=[A("located", "o", neg=True)], add=[A("located", "o")]),
            op("MOVE_HAND_TO", "o: object", pre=[A("near", "o"), A("located", "o")], add=[A("hand_at", "o")]),
            op("CLOSE_FINGERS", "o: object", pre=[A("hand_at", "o")], add=[A("grasped", "o")]),
            op("MOVE_HAND_UP", "o: object", pre=[A("grasped", "o")], add=[A("lifted", "o")],
               delete=[A("on", "o", "ground")]),
        ),
        tasks=(TaskDecl("pick_up", _params("o: object")), TaskDecl("grasp", _params("o: object"))),
        methods=(
            method("pick_up_1", "pick_up", "o", "o: object",
                   "move: GO_TO(o); look: SEARCH(o); take: grasp(o); lift: MOVE_HAND_UP(o)",
                   "move < take, look < take, take < lift"),
            method("grasp_1", "grasp", "o", "o: object", "reach: MOVE_HAND_TO(o); close: CLOSE_FINGERS(o)",
                   "reach < close"),
        ),
        affordances=(Affordance("block", ("MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP")),) if affordances else (),
    )


SEED_PLANS = {
    ("GO_TO", "SEARCH", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"),
    ("SEARCH", "GO_TO", "MOVE_HAND_TO", "CLOSE_FINGERS", "MOVE_HAND_UP"),
}


def interleave_domain() -> Domain:
    """Two unordered compound tasks whose steps must interleave: ``a1 b1 a2 b2`` is the only plan.

    a2 needs b1's effect and b2 needs a2's, so neither subtask can run to completion before the other starts.
    """
    return Domain(
        name="interleave",
        types=(TypeDecl("thing"),), objects=(ObjectDecl("x", "thing"),),
        predicates=tuple(PredicateDecl(p, (Param("o", "thing"),)) for p in ("p1", "p2", "p3", "p4")),
        operators=(
            op("a1", "o: thing", add=[A("p1", "o")], pre=[A("p1", "o", neg=True)]),
            op("b1", "o: thing", pre=[A("p1", "o")], add=[A("p2", "o")]),
            op("a2", "o: thing", pre=[A("p2", "o")], add=[A("p3", "o")]),
            op("b2", "o: thing", pre=[A("p3", "o")], add=[A("p4", "o")]),
        ),
        tasks=(TaskDecl("both", _params("o: thing")), TaskDecl("ta", _params("o: thing")),
               TaskDecl("tb", _params("o: thing"))),
        methods=(
            method("both_1", "both", "o", "o: thing", "a: ta(o); b: tb(o)"),
            method("ta_1", "ta", "o", "o: thing", "s1: a1(o); s2: a2(o)", "s1 < s2"),
            method("tb_1", "tb", "o", "o: thing", "s1: b1(o); s2: b2(o)", "s1 < s2"),
        ),
    )


def stack_domain(n_blocks: int = 3) -> Domain:
    """Lifted: `clear_all()` unstacks every block (method variables bound from on(x, y) by unification);
    `move(x, l)` has typed parameters with subtypes (table < place, block < place)."""
    blocks = [f"b{i}" for i in range(1, n_blocks + 1)]
    init = [A("on", blocks[0], "table")] + [A("on", blocks[i], blocks[i - 1]) for i in range(1, n_blocks)]
    init.append(A("clear", blocks[-1]))
    return Domain(
        name="stack",
        types=(TypeDecl("place"), TypeDecl("block", "place"), TypeDecl("table", "place")),
        objects=tuple(ObjectDecl(b, "block") for b in blocks) + (ObjectDecl("table", "table"),),
        predicates=(PredicateDecl("on", _params("x: block, y: place")), PredicateDecl("clear", _params("x: place"))),
        init=tuple(init),
        operators=(
            op("unstack", "x: block, y: block", pre=[A("on", "x", "y"), A("clear", "x")],
               add=[A("on", "x", "table"), A("clear", "y")], delete=[A("on", "x", "y")]),
        ),
        tasks=(TaskDecl("clear_all", ()),),
        methods=(
            method("clear_step", "clear_all", "", "x: block, y: block", "u: unstack(x, y); r: clear_all()",
                   "u < r", pre=[A("on", "x", "y"), A("clear", "x")]),
            method("clear_done", "clear_all", "", "", ""),
        ),
    )


def loop_domain() -> Domain:
    """Recursion without progress: `spin` decomposes into `spin`, `grow` into two `grow`s — never a plan."""
    return Domain(
        name="loop", types=(TypeDecl("thing"),), objects=(ObjectDecl("x", "thing"),),
        predicates=(PredicateDecl("p", _params("o: thing")),),
        operators=(op("act", "o: thing", pre=[A("p", "o")]),),
        tasks=(TaskDecl("spin", _params("o: thing")), TaskDecl("grow", _params("o: thing"))),
        methods=(
            method("spin_1", "spin", "o", "o: thing", "again: spin(o)"),
            method("grow_1", "grow", "o", "o: thing", "l: grow(o); r: grow(o); a: act(o)", "l < a, r < a"),
        ),
    )


HDDL_CONSTRUCTS = """domain lang
types loc, pkg, parcel < pkg
objects a, b, c: loc; p: pkg; q: parcel
predicates at(pkg, loc), seen(loc), moved(pkg)
init at(p, a), at(q, a), seen(a), seen(b)
operator MOVE(x: pkg, f: loc, g: loc) pre at(x, f), f != g add at(x, g), moved(x) del at(x, f) del forall (l: loc) seen(l)
operator MARK(x: pkg) pre moved(x) add forall (l: loc) seen(l)
task go(x: pkg, g: loc)
method go_there = go(x, g) vars f: loc pre at(x, f), f != g : m: MOVE(x, f, g), k: MARK(x) order m < k
method go_parcel = go(x, g) vars x: parcel, f: loc pre at(x, f), x == q : m: MOVE(x, f, g)
init tasks t1: go(p, b), t2: go(q, c) order t1 < t2
"""
"""forall effects, (in)equality constraints, narrowed method variables and an initial task network."""
