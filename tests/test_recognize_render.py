"""Reports in controlled language (seed 000, Fig. 2): every rendered phrase parses back, with the same CCG
lexicon, to the task term the report gives."""
from __future__ import annotations

import re

import pytest

import dsl
import grammars
from dsl.ccg import parse_command
from dsl.core.network import TaskInstance
from dsl.recognize import Recognizer, derive_recognition
from dsl.recognize.render import Renderer

SEED = ["GO_TO(block1)", "SEARCH(block1)", "MOVE_HAND_TO(block1)", "CLOSE_FINGERS(block1)", "MOVE_HAND_UP(block1)"]
TEMPLATES = [(re.compile(r"^I have done: (.*)\.$"), "done"), (re.compile(r"^To (.*), next I will: (.*)\.$"), "next"),
             (re.compile(r"^I am still to: (.*)\.$"), "goal"),
             (re.compile(r"^After that I still have to: (.*)\.$"), "missing")]
ACTION = re.compile(r"^[A-Za-z_]\w*\(.*\)$")


def term(text, renderer):
    name, _, rest = text.partition("(")
    return TaskInstance(renderer.task_of(name), tuple(a.strip() for a in rest.rstrip(")").split(",") if a.strip()))


def phrases(sentence):
    for pattern, kind in TEMPLATES:
        m = pattern.match(sentence)
        if m:
            if kind in ("done", "missing"):
                return [(kind, p) for p in m.group(1).split("; ")]
            if kind == "next":
                return [("goal", m.group(1))] + [("next", p) for p in m.group(2).split(" or ")]
            return [("goal", m.group(1))]
    raise AssertionError(f"unexpected sentence {sentence!r}")


def check_round_trip(domain, recognition, actions):
    renderer = Renderer(domain)
    rec = Recognizer(domain, recognition)
    state = rec.initial()
    checked = 0
    seen = []
    for a in actions:
        state = rec.observe(state, rec.parse(a))
        seen.append(a)
        report = rec.report(state, render=True)
        observed = {term(x, renderer) for x in seen}
        reported = {"done": {term(c.task, renderer) for c in report.completed} | observed,
                    "goal": {term(p.goal, renderer) for p in report.pending},
                    "next": {term(n, renderer) for p in report.pending for n in p.next},
                    "missing": {term(n, renderer) for p in report.pending for n in p.missing}}
        for sentence in report.sentences:
            for kind, phrase in phrases(sentence):
                if ACTION.match(phrase):       # an action the lexicon has no phrase for, as observed
                    assert term(phrase, renderer) in reported[kind], (phrase, kind)
                    checked += 1
                    continue
                parsed = parse_command(domain, phrase)
                assert parsed.ok, phrase
                (task,) = parsed.network.alpha.values()
                assert task in reported[kind], (phrase, task)
                checked += 1
    return checked


@pytest.fixture(scope="module")
def domain():
    return dsl.load(grammars.path("pick_up.mg"))


def test_section_V_A_report_reads_as_commands(domain):
    """"I have grasped the block; next I will lift up the block", in phrases of the lexicon itself."""
    rec = Recognizer(domain)
    state = rec.initial()
    for a in SEED[:4]:
        state = rec.observe(state, rec.parse(a))
    assert rec.report(state, render=True).sentences == (
        "I have done: grasp the block.", "To pick up the block, next I will: lift up the block.")


@pytest.mark.parametrize("order", [SEED, [SEED[1], SEED[0]] + SEED[2:]])
def test_every_rendered_phrase_parses_back_hand_written_lexicon(domain, order):
    assert check_round_trip(domain, None, order) >= 5


def test_every_rendered_phrase_parses_back_derived_lexicon(domain):
    assert check_round_trip(domain, derive_recognition(domain), SEED) >= 8


def test_ambiguous_objects_are_described_uniquely_or_not_at_all():
    text = grammars.path("pick_up.mg").read_text(encoding="utf-8")
    two = dsl.loads(text.replace("objects block1: block; ground: location",
                                 "objects block1, block2: block; ground: location"), path="two.mg")
    renderer = Renderer(two)
    assert renderer.phrase("PickUp", ("block1",)) == "pick up the wooden block"
    assert renderer.phrase("PickUp", ("block2",)) is None
    actions = ["GO_TO(block1)", "GO_TO(block2)", "SEARCH(block2)", "SEARCH(block1)", "MOVE_HAND_TO(block1)"]
    assert check_round_trip(two, None, actions) >= 3


def test_section_III_A_each_primitive_the_robot_completes_is_reported():
    """After GO_TO the robot says it moved (the seed's MoveTo category is GO_TO's own), then what comes next."""
    domain = dsl.load(str(grammars.path("pick_up.mg")))
    rec = Recognizer(domain)
    after_go_to = rec.observe(rec.initial(), rec.parse("GO_TO(block1)"))
    after_search = rec.observe(after_go_to, rec.parse("SEARCH(block1)"))
    first, second = rec.report(after_go_to, render=True), rec.report(after_search, render=True)
    assert first.sentences[0] == "I have done: move to the block."
    assert second.sentences[0] == "I have done: move to the block; search the block."
    assert "next I will: reach out to the block" in second.sentences[1]
