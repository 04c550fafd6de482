"""CCG parsing of operator commands (seed 000, Sections IV and V.C): categories, combinators, the packed chart."""
from __future__ import annotations

import pytest

import dsl
import grammars
from dsl.core.category import Atomic, Functor, SetFunctor
from dsl.ccg import format_derivation, parse_chart, parse_command, unify
from dsl.ccg.chart import Derivation
from dsl.ccg.rules import (Sign, backward_application, backward_composition, backward_crossed_composition,
                           forward_application, forward_composition, forward_raise, raise_targets)
from dsl.core.diagnostics import MgError
from dsl.core.lam import App, Const, Lam, Var, format_term
from dsl.frontend.parser import parse_category, parse_term

NP, N, S, PP = Atomic("NP"), Atomic("N"), Atomic("S"), Atomic("PP")


def sign(category: str, term: str) -> Sign:
    return Sign(parse_category(category), parse_term(term))


def lfs(domain, text, start="S"):
    return [format_term(lf) for lf, _, _ in parse_chart(domain, text, start=start).readings]


# ----------------------------------------------------------------------------------------------- categories


def test_feature_unification():
    sg, pl = Atomic("NP", ("sg",)), Atomic("NP", ("pl",))
    assert unify(sg, NP) == sg and unify(NP, sg) == sg
    assert unify(sg, pl) is None
    assert unify(Atomic("NP", ("3", "sg")), sg) == Atomic("NP", ("3", "sg"))
    assert unify(Functor(S, "\\", sg), Functor(S, "\\", NP)) == Functor(S, "\\", sg)
    assert unify(Functor(S, "\\", sg), Functor(S, "/", sg)) is None
    assert unify(NP, N) is None


def test_set_arguments_unify_in_any_order():
    a = SetFunctor(S, "\\", (NP, PP))
    b = SetFunctor(S, "\\", (PP, NP))
    assert unify(a, b) is not None
    assert unify(SetFunctor(S, "\\", (NP,)), Functor(S, "\\", NP)) == Functor(S, "\\", NP)


# ----------------------------------------------------------------------------------------------- combinators


def test_section_IV_combinators_build_their_lambda_terms():
    f = sign("S/NP", r"\x. pick_up(x)")
    a = sign("NP", "the(block)")
    assert forward_application(f, a) == [Sign(S, parse_term("pick_up(the(block))"))]
    assert backward_application(a, sign(r"S\NP", r"\x. fall(x)")) == [Sign(S, parse_term("fall(the(block))"))]
    [fc] = forward_composition(sign("S/S", r"\s. now(s)"), f)
    assert fc.category == parse_category("S/NP") and format_term(fc.lf) == r"\x. now(pick_up(x))"
    [bc] = backward_composition(sign(r"S\NP", r"\x. g(x)"), sign(r"S\S", r"\s. h(s)"))
    assert bc.category == parse_category(r"S\NP") and format_term(bc.lf) == r"\x. h(g(x))"
    [bx] = backward_crossed_composition(sign(r"(S\NP)/NP", r"\y. \x. g(x, y)"),
                                        sign(r"(S\NP)\(S\NP)", r"\v. \x. h(v(x))"))
    assert bx.category == parse_category(r"(S\NP)/NP") and format_term(bx.lf) == r"\x. \y. h(g(y, x))"
    assert backward_crossed_composition(sign("S/NP", r"\x. g(x)"), sign(r"S\S", r"\s. h(s)")) == []
    raised = forward_raise(a, S)
    assert raised.category == parse_category(r"S/(S\NP)") and format_term(raised.lf) == r"\x. x(the(block))"
    assert forward_application(f, sign("N", "block")) == []


def test_set_argument_semantics_follow_declared_order():
    put = sign(r"S\{NP, PP}", r"\o. \l. put(o, l)")
    after_pp = backward_application(sign("PP", "on(table)"), put)
    after_np = backward_application(sign("NP", "box"), put)
    assert [s.category for s in after_pp] == [Functor(S, "\\", NP)]
    assert [s.category for s in after_np] == [Functor(S, "\\", PP)]
    [from_pp] = backward_application(sign("NP", "box"), after_pp[0])
    [from_np] = backward_application(sign("PP", "on(table)"), after_np[0])
    assert from_pp == from_np == Sign(S, parse_term("put(box, on(table))"))


def test_raise_targets_come_from_the_lexicon():
    targets = raise_targets([parse_category(r"(S\NP)/NP"), parse_category("S/NP")], ["NP"])
    assert targets.forward == {"NP": (S,)}
    assert set(targets.backward["NP"]) == {parse_category(r"S\NP"), S}


# ----------------------------------------------------------------------------------------------- seed examples

DERIVATION_1 = r"""
domain robots
types object, robot < object, block < object
objects r1: robot; b1: block
task grasp(o: object)
categories S, NP, N
lexicon
  "the"   : NP/N      := \p. the(p)
  "robot" : N         := robot
  "block" : N         := block
  "grasp" : (S\NP)/NP := \y. \x. grasp(y)
"""


def test_section_IV_derivation_1_the_robot_grasp_the_block():
    domain = dsl.loads(DERIVATION_1)
    result = parse_command(domain, "the robot grasp the block")
    assert result.ok
    [reading] = result.readings
    assert format_term(reading.lf) == "grasp(the(block))"
    d = reading.derivation
    # the seed's derivation (1): [[the robot]NP [grasp [the block]NP]S\NP]S by >, >, > and <
    assert (d.rule, str(d.category)) == ("<", "S")
    subject, vp = d.children
    assert (subject.rule, str(subject.category), subject.start, subject.end) == (">", "NP", 0, 2)
    assert (vp.rule, str(vp.category), vp.start, vp.end) == (">", "S\\NP", 2, 5)
    assert (vp.children[1].rule, str(vp.children[1].category)) == (">", "NP")
    text = format_derivation(d, result.tokens).splitlines()
    assert text[0].split() == ["the", "robot", "grasp", "the", "block"]
    assert text[1].split() == ["NP/N", "N", "(S\\NP)/NP", "NP/N", "N"]
    assert text[-2].endswith("<") and text[-1].strip() == "S"
    # [the robot]>T >B grasp, then > [the block] means the same but is not in Eisner normal form
    assert reading.derivation_count == 1
    assert result.network.to_json()["tasks"] == [{"id": "t1", "task": "grasp", "args": ["b1"]}]


@pytest.fixture(scope="module")
def pick_up():
    return dsl.load(grammars.path("pick_up.mg"))


@pytest.mark.parametrize("phrase, operator", [
    ("move to the block", "GO_TO"), ("search the block", "SEARCH"), ("reach out to the block", "MOVE_HAND_TO"),
    ("lift up the block", "MOVE_HAND_UP"),
])
def test_table_I_language_translation(pick_up, phrase, operator):
    result = parse_command(pick_up, phrase)
    assert result.ok, result.errors
    assert format_term(result.readings[0].lf) == f"{operator}(the(block))"
    assert [str(result.network.alpha[l]) for l in result.network.labels] == [f"{operator}(block1)"]


def test_table_I_the_block_is_the_type_raised_noun_phrase(pick_up):
    [entry] = [e for e in pick_up.lexicon if e.text == "the block"]
    assert entry.category == parse_category(r"S\(S/NP)")
    applied = parse_chart(pick_up, "move to the block").readings[0][0]
    assert applied == App(Const("GO_TO"), (App(Const("the"), (Const("block"),)),))


def test_table_I_close_fingers_takes_its_object_from_the_previous_task(pick_up):
    result = parse_command(pick_up, "reach out to the block then close fingers")
    assert result.ok
    assert [str(result.network.alpha[l]) for l in result.network.labels] == ["MOVE_HAND_TO(block1)",
                                                                             "CLOSE_FINGERS(block1)"]
    alone = parse_command(pick_up, "close fingers")
    assert [e.code for e in alone.errors] == ["E610"]


def test_section_III_A_level_0_command(pick_up):
    result = parse_command(pick_up, "Robot pick up the wooden block from the ground")
    assert result.ok, result.errors
    assert format_term(result.readings[0].lf) == "pick_up(from(the(and(block, wooden)), the(ground)))"
    assert result.network.to_json() == {"tasks": [{"id": "t1", "task": "pick_up", "args": ["block1"]}],
                                        "order": []}


# ----------------------------------------------------------------------------------------------- features, sets

AGREEMENT = r"""
domain agreement
types object, block < object, robot < object
objects r1: robot; b1: block
task pick_up(o: object)
categories S, NP, N
lexicon
  "a"        : NP[sg]/N[sg]      := \p. a(p)
  "the"      : NP/N              := \p. the(p)
  "block"    : N[sg]             := block
  "blocks"   : N[pl]             := block
  "robot"    : NP[sg]            := r1
  "robots"   : NP[pl]            := robot
  "picks up" : (S\NP[sg])/NP     := \y. \x. pick_up(y)
  "pick up"  : (S\NP[pl])/NP     := \y. \x. pick_up(y)
"""


def test_feature_agreement():
    domain = dsl.loads(AGREEMENT)
    assert lfs(domain, "robot picks up a block") == ["pick_up(a(block))"]
    assert lfs(domain, "robots pick up the blocks") == ["pick_up(the(block))"]
    assert lfs(domain, "the block picks up a block") == ["pick_up(a(block))"]  # NP unifies with NP[sg]
    for bad in ("robot picks up a blocks", "robots picks up the block", "robot pick up the block"):
        with pytest.raises(MgError) as info:
            parse_chart(domain, bad)
        assert [d.code for d in info.value.diagnostics] == ["E602"]


SETS = r"""
domain sets
types object, box < object, table < object
objects box1: box; table1: table
task put(o: object, l: object)
categories S, NP, PP
lexicon
  "the box"      : NP            := the(box)
  "on the table" : PP            := the(table)
  "put"          : S\{NP, PP}    := \o. \l. put(o, l)
  "place"        : S/{NP, PP}    := \o. \l. put(o, l)
"""


def test_set_arguments_consumed_in_either_order():
    domain = dsl.loads(SETS)
    expected = ["put(the(box), the(table))"]
    assert lfs(domain, "the box on the table put") == expected
    assert lfs(domain, "on the table the box put") == expected
    assert lfs(domain, "place the box on the table") == expected
    assert lfs(domain, "place on the table the box") == expected
    result = parse_command(domain, "place on the table the box")
    assert [str(result.network.alpha[l]) for l in result.network.labels] == ["put(box1, table1)"]
    with pytest.raises(MgError):
        parse_chart(domain, "the box the box put")


# ----------------------------------------------------------------------------------------------- NLTK-style lexicon

NLTK_STYLE = r"""
# The relative-clause and coordination lexicon of NLTK's CCG demo (nltk.ccg.chart.demo), with explicit
# coordination categories instead of NLTK's polymorphic `var\.,var/.,var`.
domain kitchen
types object, person < object, food < object
objects i, you: person; bacon, mushrooms, parsnips: food
predicates cook(p: person, f: food), eat(p: person, f: food), will(p: person)
categories S, NP, N, VP
lexicon
  "i"         : NP            := i
  "you"       : NP            := you
  "the"       : NP/N          := \p. the(p)
  "bacon"     : N             := bacon
  "mushrooms" : N             := mushrooms
  "parsnips"  : N             := parsnips
  "cook"      : VP/NP         := \y. \x. cook(x, y)
  "eat"       : VP/NP         := \y. \x. eat(x, y)
  "will"      : (S\NP)/VP     := \v. \x. and(will(x), v(x))
  "might"     : (S\NP)/VP     := \v. \x. v(x)
  "which"     : (N\N)/(S/NP)  := \r. \n. with(n, r)
  "and"       : ((VP/NP)\(VP/NP))/(VP/NP) := \g. \f. \y. \x. and(f(y, x), g(y, x))
  "and"       : (NP\NP)/NP    := \b. \a. and(a, b)
  "and"       : (N\N)/N       := \b. \a. and(a, b)
  "and"       : (S\S)/S       := \b. \a. and(a, b)
"""


@pytest.fixture(scope="module")
def kitchen():
    return dsl.loads(NLTK_STYLE)


@pytest.mark.parametrize("text, start, count", [
    ("i will cook the bacon", "S", 1),
    ("i will cook and eat the bacon", "S", 1),                   # TV coordination
    ("i will cook and eat and cook the bacon", "S", 1),          # associative: one reading, not two
    ("the bacon which i will cook", "NP", 1),                    # relative clause: raising + composition
    ("the bacon which i will cook and eat", "NP", 1),
    ("the mushrooms and the bacon and the parsnips", "NP", 1),
    ("i will cook the bacon and you might eat the parsnips", "S", 1),
    ("i will cook the bacon and mushrooms which you will eat", "S", 2),   # genuine attachment ambiguity
    ("i might eat the bacon and mushrooms and parsnips which you will cook", "S", 3),
])
def test_nltk_style_lexicon_distinct_logical_forms(kitchen, text, start, count):
    assert len(lfs(kitchen, text, start)) == count


def test_relative_clause_logical_form(kitchen):
    assert lfs(kitchen, "the bacon which i will cook", "NP") == [r"the(with(bacon, \x. and(will(i), cook(i, x))))"]


def test_coordination_chain_has_one_reading_with_catalan_many_derivations(kitchen):
    text = "the bacon and the bacon and the bacon and the bacon and the bacon"
    [(lf, _, derivations)] = parse_chart(kitchen, text, start="NP").readings
    assert format_term(lf) == "and(" + ", ".join(["the(bacon)"] * 5) + ")"
    # at least the Catalan(4) = 14 bracketings of four "and"s (type raising adds normal-form derivations
    # through composition), all packed into one chart entry with one logical form
    assert derivations >= 14
    assert len(parse_chart(kitchen, text, start="NP").forest.complete("NP")) == 1


def test_chart_stays_small_under_spurious_ambiguity(kitchen):
    sizes = []
    for n in (2, 4, 8):
        text = " and ".join(["the bacon"] * n)
        sizes.append(parse_chart(kitchen, text, start="NP").forest.items)
    assert sizes[2] < 8 * sizes[1]  # polynomial (cubic at worst), never Catalan


def test_chart_size_limit(kitchen):
    with pytest.raises(MgError) as info:
        parse_chart(kitchen, " and ".join(["the bacon"] * 6), max_chart_items=20, start="NP")
    [d] = info.value.diagnostics
    assert d.code == "E607" and "--max-chart-items" in d.message


def test_derivations_are_listed_in_normal_form(kitchen):
    chart = parse_chart(kitchen, "the bacon and the bacon and the bacon", start="NP")
    [entry] = chart.forest.complete("NP")
    all_of = chart.forest.derivations(entry)
    assert len(all_of) == 2 and len(set(all_of)) == 2
    assert all(isinstance(d, Derivation) and d.lf == entry.sign.lf for d in all_of)
    with pytest.raises(MgError) as info:
        chart.forest.derivations(entry, limit=1)
    assert info.value.diagnostics[0].code == "E612"


def test_unknown_words_and_longest_match(pick_up):
    chart = parse_chart(pick_up, "Move To Near the block")
    assert [t.phrase for t in chart.tokens] == ["move to near", "the block"]
    with pytest.raises(MgError) as info:
        parse_chart(pick_up, "pick up the wodden blok!")
    diags = info.value.diagnostics
    assert [(d.code, d.span.column) for d in diags] == [("E601", 13), ("E601", 20)]
    assert "'wooden'" in diags[0].notes[0] and "'block'" in diags[1].notes[0]


def test_lexicon_terms_are_applied_as_lambda_terms():
    f = Lam("x", App(Var("x"), (Const("CLOSE_FINGERS"),)))
    [s] = backward_application(Sign(parse_category("S/A"), Lam("a", Var("a"))),
                               Sign(parse_category(r"S\(S/A)"), f))
    assert s.lf == Const("CLOSE_FINGERS")


# ----------------------------------------------------------------------------------------------- soundness

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from dsl.core.category import Category  # noqa: E402
from dsl.ccg.chart import build_chart  # noqa: E402
from dsl.ccg.command import lexical_signs  # noqa: E402
from dsl.ccg.rules import RaiseTargets  # noqa: E402
from dsl.ccg.unify import result_chain  # noqa: E402


def _application_sentence(draw, lexicon, goal: Category, depth: int, generable) -> list[str]:
    """Words that derive `goal` by application alone: a lexical functor whose result chain reaches `goal`,
    with each argument generated on its side (the outermost argument next to the functor)."""
    choices = [c for c in _choices(lexicon, goal) if all(generable(f.argument) for f in c[1])]
    assert choices, goal
    if depth <= 0:  # bottom out: functors not asking for the goal again, with the fewest arguments
        choices = [c for c in choices if all(unify(f.argument, goal) is None for f in c[1])] or choices
        fewest = min(len(p) for _, p in choices)
        choices = [c for c in choices if len(c[1]) == fewest]
    phrase, peeled = draw(st.sampled_from(sorted(choices, key=lambda c: (len(c[1]), c[0], str(c[1])))))
    left, right = [], []
    for functor in peeled:  # outermost argument first
        words = _application_sentence(draw, lexicon, functor.argument, depth - 1, generable)
        if functor.direction == "/":
            right.extend(words)
        else:
            left[:0] = words
    return left + [phrase] + right


def _choices(lexicon, goal):
    out = []
    for phrase, signs in lexicon.items():
        for s in signs:
            chain = result_chain(s.category)
            if any(isinstance(c, SetFunctor) for c in chain):
                continue
            out.extend((phrase, chain[:n]) for n, c in enumerate(chain) if unify(c, goal) is not None)
    return out


def _generable_in(lexicon):
    """Categories some application-only derivation over `lexicon` produces (least fixpoint, memoized)."""
    known: dict = {}

    def generable(goal, visiting=frozenset()) -> bool:
        if goal in known:
            return known[goal]
        if goal in visiting:
            return False
        ok = any(all(generable(f.argument, visiting | {goal}) for f in peeled)
                 for _, peeled in _choices(lexicon, goal))
        if ok or not visiting:
            known[goal] = ok
        return ok

    return generable


@st.composite
def application_sentences(draw, lexicon, goal):
    return _application_sentence(draw, lexicon, goal, draw(st.integers(1, 3)), _generable_in(lexicon))


@pytest.mark.parametrize("name, exact", [("kitchen", False), ("tabletop", True), ("pick_up", True)])
def test_normal_form_chart_keeps_every_reading_application_derives(name, exact):
    """Packing, the normal-form constraints and pruning lose no reading; without coordination of functor categories
    (tabletop, pick_up: only NP and S coordinate) composition and raising add none either. The kitchen
    lexicon coordinates VP/NP, so non-constituent coordination ("cook and [cook the bacon and]") gives CCG
    readings that application alone cannot."""
    domain = dsl.loads(NLTK_STYLE) if name == "kitchen" else dsl.load(grammars.path(f"{name}.mg"))
    signs = lexical_signs(domain)
    targets = raise_targets([e.category for e in domain.lexicon], domain.raisable)

    @settings(max_examples=30, deadline=None, suppress_health_check=list(HealthCheck))
    @given(application_sentences(signs, S))
    def check(words):
        lexical = [signs[w] for w in words]
        only_application = build_chart(lexical, RaiseTargets({}, {}), rules=(">", "<"))
        everything = build_chart(lexical, targets, prune=False)
        pruned = build_chart(lexical, targets)
        expected = {e.sign.lf for e in only_application.complete("S")}
        found = {e.sign.lf for e in everything.complete("S")}
        assert expected, words
        assert found == expected if exact else found >= expected
        assert {e.sign.lf for e in pruned.complete("S")} == found  # pruning loses nothing

    check()


def test_complete_parses_differing_only_in_features_are_one_reading():
    domain = dsl.loads(DERIVATION_1 + '  "grab" : S[imp]/NP := \\y. grasp(y)\n  "grab" : S/NP := \\y. grasp(y)\n')
    [(lf, _, count)] = parse_chart(domain, "grab the block").readings
    assert format_term(lf) == "grasp(the(block))" and count == 2


def test_tokenizer_punctuation_and_code_point_columns():
    from dsl.ccg.tokenize import tokenize
    phrases = [("move", "to"), ("the", "block"), (",",), (";",), ("then",)]
    tokens = tokenize("«Move  to» the block, then; the block!", phrases)
    assert [t.phrase for t in tokens] == ["move to", "the block", ",", "then", ";", "the block"]
    assert [(t.text, t.column, t.end_column) for t in tokens[:3]] == [("Move  to", 2, 10), ("the block", 12, 21),
                                                                     (",", 21, 22)]
    with pytest.raises(MgError) as info:
        tokenize("move to the blöck", phrases)
    first, second = info.value.diagnostics  # "the" starts a phrase that does not follow; "blöck" is unknown
    assert (first.code, first.span.column, first.span.end_column) == ("E601", 9, 12)
    assert "not a complete lexicon phrase" in first.message and "'the block'" in first.notes[0]
    assert (second.code, second.span.column, second.span.end_column) == ("E601", 13, 18)


def test_sequence_markers_comma_and_semicolon():
    domain = dsl.load(grammars.path("tabletop.mg"))
    result = parse_command(domain, "move to the blue block, search it; grasp it then lift up it")
    assert result.ok
    assert format_term(result.readings[0].lf) == "seq(GO_TO(the(and(blue, block))), SEARCH(it), grasp(it), " \
                                                 "MOVE_HAND_UP(it))"
    net = result.network
    assert [str(net.alpha[l]) for l in net.labels] == ["GO_TO(blue_small)", "SEARCH(blue_small)",
                                                       "grasp(blue_small)", "MOVE_HAND_UP(blue_small)"]


def test_derivation_text_and_json_show_raising_and_composition(kitchen):
    from dsl.ccg import derivation_to_json
    chart = parse_chart(kitchen, "the bacon which i will cook", start="NP")
    [(_, d, _)] = chart.readings
    text = format_derivation(d, chart.tokens)
    lines = text.splitlines()
    assert lines[0].split() == ["the", "bacon", "which", "i", "will", "cook"]
    assert ">T" in text and ">B" in text and lines[-1].strip() == "NP"
    tree = derivation_to_json(d, chart.tokens)
    assert (tree["rule"], tree["category"], tree["span"], tree["text"]) == (">", "NP", [0, 6],
                                                                         "the bacon which i will cook")

    def leaves(node):
        return [node] if not node["children"] else [x for c in node["children"] for x in leaves(c)]

    assert [(l["rule"], l["text"]) for l in leaves(tree)] == [("lex", w) for w in lines[0].split()]
    rules = set()

    def walk(node):
        rules.add(node["rule"])
        for c in node["children"]:
            walk(c)

    walk(tree)
    assert {">T", ">B", ">", "<"} <= rules
