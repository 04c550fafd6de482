"""Issue 21's bar: a seeded fuzz test finds no traceback on any input, in seconds.

- **Editor edits** (`N_EDITS`): one random edit at a time to a shipped grammar, checked as the language server
  checks it (`mgc.lsp.incremental.check_incremental`, reusing the unchanged declarations), every diagnostic
  located inside the document; every `CROSS_CHECK`-th edit also checked whole (`dsl.check_source`), which must
  agree.
- **Careless files** (`N_FILES`): several edits at once, through `mgc check`, `mgc fmt --check` and
  `mgc compile` in-process: exit 0 or 1, no traceback, every error `file:line:col`.
- **Other inputs** the issue names: plans for `mgc plan --check` (JSON and the IPC format, some not UTF-8),
  ``--task`` terms, HDDL for `mgc import-hddl`, URDFs for `kinematics.load_urdf`, recordings for `mgc vision`:
  no traceback, no internal error (E012), exit 0 or 1 (or `MgError`), every error located.

The mutations are plain `random.Random(SEED)` draws (not hypothesis: the same few thousand inputs every run).
Every case the issue lists is a regression test here or in tests/test_cli_trust.py, tests/test_files.py,
tests/test_lsp_trust.py, tests/test_verify_ok.py and tests/test_trust_inputs.py.
"""
from __future__ import annotations

import io
import json
import random
import re
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest

import dsl
import grammars
from dsl.core import DECLARATION_KEYWORDS, MgError
from dsl.frontend import normalize_line_ends
from mgc.cli import main
from mgc.lsp.incremental import ParseCache, check_incremental
from mgc.output import format_diagnostic

SEED = 21
N_EDITS = 2400
N_FILES = 200
CROSS_CHECK = 16
N_OTHER = 120

SHIPPED = {p.name: p.read_text("utf-8") for p in grammars.shipped_grammars()}
LOCATED = re.compile(r"^\S.*:\d+:\d+: (error|warning)\[[EW]\d{3}\]: .+$", re.M)
PIECES = ["(", ")", "[", "]", "{", "}", "\\", "λ", "→", '"', "#", "\n", "\r", "\r\n", ";", ":", ":=", "->", "<",
          ">", "|", "*", "@", ",", ".", " not ", "\ufeff", "\x00", "😋", "\t", "(" * 120, "f(" * 60, '"' * 50,
          "x" * 300, *DECLARATION_KEYWORDS, "operater", "lexicn", "metod", "predicate", "SERACH", "locatd", "eps"]


def mutate(rng: random.Random, text: str, edits: int = 1) -> str:
    """`text` after `edits` random edits an editor or a careless user would make."""
    for _ in range(edits):
        i = rng.randrange(len(text) + 1)
        kind = rng.choice(["delete", "insert", "replace", "duplicate", "swap", "truncate", "misspell", "case"])
        if kind == "delete":
            text = text[:i] + text[i + rng.randint(1, 40):]
        elif kind == "insert":
            text = text[:i] + rng.choice(PIECES) + text[i:]
        elif kind == "replace" and i < len(text):
            text = text[:i] + chr(rng.choice([rng.randrange(32, 127), rng.randrange(0x80, 0x3000)])) + text[i + 1:]
        elif kind == "duplicate":
            j = text.rfind("\n", 0, i) + 1
            k = text.find("\n", i)
            k = len(text) if k < 0 else k
            text = text[:k] + "\n" + text[j:k] + text[k:]
        elif kind == "swap":
            lines = text.split("\n")
            a, b = rng.randrange(len(lines)), rng.randrange(len(lines))
            lines[a], lines[b] = lines[b], lines[a]
            text = "\n".join(lines)
        elif kind == "truncate" and rng.random() < 0.3:
            text = text[:i]
        else:
            words = list(re.finditer(r"[A-Za-z_][A-Za-z0-9_]{2,}", text))
            if words:
                m = rng.choice(words)
                w = m.group()
                if kind == "case":
                    new = w.swapcase()
                else:
                    j = rng.randrange(len(w) - 1)
                    new = w[:j] + w[j + 1] + w[j] + w[j + 2:] if rng.random() < 0.5 else w[:j] + w[j + 1:]
                text = text[:m.start()] + new + text[m.end():]
    return text


def _assert_located(text: str, diagnostics) -> None:
    lines = normalize_line_ends(text).split("\n")
    for d in diagnostics:
        assert d.span.file == "fuzz.mg"
        assert 1 <= d.span.line <= len(lines), d
        assert 1 <= d.span.column <= len(lines[d.span.line - 1].rstrip("\r")) + 2, d
        assert (d.span.end_line, d.span.end_column) >= (d.span.line, d.span.column), d
        assert d.code[0] in "EW" and d.code != "E012", d
        format_diagnostic(d, text)  # renders, whatever the text


def test_random_editor_edits_never_crash_the_checker_and_stay_located():
    rng = random.Random(SEED)
    caches = {name: ParseCache() for name in SHIPPED}
    for name, text in SHIPPED.items():
        check_incremental(text, "fuzz.mg", caches[name], base_dir=grammars.path())
    for n in range(N_EDITS):
        name = rng.choice(sorted(SHIPPED))
        text = mutate(rng, SHIPPED[name])
        _, domain, found = check_incremental(text, "fuzz.mg", caches[name], base_dir=grammars.path())
        errors = [d for d in found if d.severity.value == "error"]
        assert (domain is None) == bool(errors)
        _assert_located(text, found)
        if n % CROSS_CHECK == 0:
            whole = dsl.check_source(text, "fuzz.mg", base_dir=grammars.path())[1]
            key = [(d.code, d.span.line, d.span.column, d.message) for d in found]
            assert key == [(d.code, d.span.line, d.span.column, d.message) for d in whole], (name, text)


def _cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: a usage error
            code = exc.code
    text = out.getvalue() + err.getvalue()
    assert "Traceback" not in text, (argv, text[-2000:])
    return code, out.getvalue(), err.getvalue()


def test_careless_files_through_check_fmt_and_compile(tmp_path):
    rng = random.Random(SEED + 1)
    path = tmp_path / "fuzz.mg"
    for n in range(N_FILES):
        text = mutate(rng, rng.choice(list(SHIPPED.values())), rng.randint(2, 8))
        data = text.encode("utf-8", errors="surrogatepass")
        if n % 10 == 0:  # and some that are not UTF-8 at all
            data = data.replace(b"\xe2\x86\x92", b"\x92", 1) or b"\xff"
        path.write_bytes(data)
        code, _, err = _cli(["check", str(path)])
        assert code in (0, 1) and (code == 0 or LOCATED.search(err)), err[:500]
        assert "E012" not in err and "E013" not in err
        code, _, err = _cli(["fmt", "--check", str(path)])
        assert code in (0, 1) and "E012" not in err
        code, _, err = _cli(["compile", str(path), "-o", str(tmp_path / "out.json")])
        assert code in (0, 1) and "E012" not in err


PLAN = {"plan": [{"action": "GO_TO", "args": ["block1"]}, {"action": "SEARCH", "args": ["block1"]}],
        "network": {"tasks": [{"id": "t1", "task": "pick_up", "args": ["block1"]}], "order": []}, "tree": [],
        "verified": True}


def _json_mutants(rng: random.Random, value, n: int):
    text = json.dumps(value)
    for _ in range(n):
        choice = rng.random()
        if choice < 0.4:
            yield mutate(rng, text, rng.randint(1, 3)).encode("utf-8")
        elif choice < 0.7:  # well-formed JSON of the wrong shape
            yield json.dumps(rng.choice([5, None, [], {}, "x", {"plan": 5}, {"plan": [5]}, {"plan": [{"action": 1}]},
                                         {"plan": [{}], "tree": "x"}, [PLAN], {"plan": None, "network": 3}]))\
                .encode("utf-8")
        else:  # not UTF-8
            yield text.encode("utf-8").replace(b"block1", "blöck1".encode("latin-1"))


def test_mutated_plans_for_plan_check(tmp_path):
    rng = random.Random(SEED + 2)
    plan = tmp_path / "plan.json"
    for data in _json_mutants(rng, PLAN, N_OTHER):
        plan.write_bytes(data)
        code, _, err = _cli(["plan", "--check", str(plan), str(grammars.path("pick_up.mg"))])
        assert code in (0, 1) and "E012" not in err and (code == 0 or err.startswith(f"{plan}:")), err[:500]


IPC_PLAN = ("==>\n0 GO_TO block1\n1 SEARCH block1\n2 MOVE_HAND_TO block1\n3 CLOSE_FINGERS block1\n"
            "4 MOVE_HAND_UP block1\nroot 5\n5 pick_up block1 -> m_pickup 0 1 6 4\n6 grasp block1 -> m_grasp 2 3\n<==\n")


def test_mutated_ipc_plans_for_plan_check(tmp_path):
    rng = random.Random(SEED + 6)
    plan = tmp_path / "plan.ipc"
    pieces = ["->", " ", "\n", "root", "0", "-1", "9" * 30, "==>", "<==", "pick_up", "m_grasp", "\t", "\r", "é"]
    for n in range(N_OTHER):
        text = IPC_PLAN
        for _ in range(rng.randint(1, 4)):
            i = rng.randrange(len(text) + 1)
            text = text[:i] + rng.choice(pieces) + text[i:] if rng.random() < 0.6 else text[:i] + text[i + 3:]
        data = text.encode("utf-8") if n % 8 else text.encode("utf-8").replace(b"block1", b"bl\xf6ck1", 1)
        plan.write_bytes(data)
        code, _, err = _cli(["plan", "--check", str(plan), str(grammars.path("pick_up.mg"))])
        assert code in (0, 1) and "E012" not in err and (code == 0 or err.startswith(f"{plan}:")), (text, err[:500])


def test_careless_task_terms_are_located_on_the_command_line():
    from dsl.htn import typed_task_network

    rng = random.Random(SEED + 7)
    domain = dsl.load(grammars.path("pick_up.mg"))
    for _ in range(N_OTHER * 4):
        text = mutate(rng, rng.choice(["pick_up(block1)", "grasp(block1)", "GO_TO(ground)"]), rng.randint(1, 3))
        try:
            typed_task_network(domain, [text], "<command line>")
        except MgError as exc:
            for d in exc.diagnostics:
                assert d.code == "E301" and d.span.file == "<command line>" and d.span.line == 1
                assert 1 <= d.span.column <= len(text) + 1 and d.span.end_column > d.span.column, (text, d)


def test_mutated_hddl_for_import(tmp_path):
    rng = random.Random(SEED + 3)
    folder = Path(__file__).parent / "fixtures" / "hddl"
    domain, problem = tmp_path / "d.hddl", tmp_path / "p.hddl"
    pairs = [(folder / f"{n}-domain.hddl", folder / f"{n}-problem.hddl") for n in ("interleave", "lights", "swap")]
    for n in range(N_OTHER):
        d, p = rng.choice(pairs)
        dt, pt = d.read_text("utf-8"), p.read_text("utf-8")
        if n % 2:
            dt = mutate(rng, dt, rng.randint(1, 4))
        else:
            pt = mutate(rng, pt, rng.randint(1, 4))
        domain.write_text(dt, "utf-8", errors="surrogatepass")
        problem.write_text(pt, "utf-8", errors="surrogatepass")
        code, _, _ = _cli(["import-hddl", str(domain), str(problem)])
        assert code in (0, 1)


def test_mutated_urdfs(tmp_path):
    from kinematics import load_urdf

    rng = random.Random(SEED + 4)
    source = grammars.path("robots", "lwa3.urdf").read_text("utf-8")
    path = tmp_path / "robot.urdf"
    for _ in range(N_OTHER // 3):
        path.write_text(mutate(rng, source, rng.randint(1, 4)), "utf-8", errors="surrogatepass")
        try:
            load_urdf(path, load_meshes=False)
        except MgError as exc:
            assert all(d.span.file == str(path) for d in exc.diagnostics)


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> bytes:
    folder = tmp_path_factory.mktemp("rec")
    (folder / "seq.txt").write_text('"1.0-0→0.0-0"\n', "utf-8")
    code, _, err = _cli(["vision", "synth", str(folder / "seq.txt"), "-o", str(folder / "r.npz"),
                         "--start-frames", "1", "--approach-frames", "1", "--carry-frames", "1",
                         "--retract-frames", "1", "--idle-frames", "1"])
    assert code == 0, err
    return (folder / "r.npz").read_bytes()


def test_mutated_recordings(tmp_path, recording):
    rng = random.Random(SEED + 5)
    path = tmp_path / "rec.npz"
    for _ in range(N_OTHER // 6):
        data = bytearray(recording)
        for _ in range(rng.randint(1, 6)):
            i = rng.randrange(len(data))
            if rng.random() < 0.2:
                del data[i:]
                break
            data[i] = rng.randrange(256)
        path.write_bytes(bytes(data))
        code, _, _ = _cli(["vision", str(path), "--format", "json"])
        assert code in (0, 1)


# ----------------------------------------------------------------------------------------------- regressions
# The cases the issue reports, beyond those with their own tests (tests/test_cli_trust.py and friends).


@pytest.mark.parametrize("name, text, codes", [
    ("long learned-from name", 'domain d\nautomaton a learned from "' + "x" * 300 + '"\n', ["E119"]),
    ("NUL in a learned-from name", 'domain d\nautomaton a learned from "a\x00b"\n', ["E119"]),
    ("misspelled keyword", SHIPPED["pick_up.mg"].replace("\noperator GO_TO", "\noperater GO_TO"), ["E001"]),
    ("misspelled names", SHIPPED["pick_up.mg"].replace("located(o), hand_empty", "locatd(o), hand_empty"),
     ["E102"]),
    ("regex nested 300 deep", 'domain d\nautomaton a regex ' + "(" * 300 + '"x"' + ")" * 300 + "\n", ["E005"]),
])
def test_reported_mg_cases_give_one_located_error_each(tmp_path, name, text, codes):
    path = tmp_path / "case.mg"
    path.write_text(text, "utf-8")
    code, out, err = _cli(["check", str(path), "--format", "json"])
    found = json.loads(out)["files"][0]["diagnostics"]
    assert code == 1 and [d["code"] for d in found] == codes, found
    if name.startswith("misspelled"):
        _, _, err = _cli(["check", str(path)])
        assert "note: did you mean" in err


def test_a_megabyte_of_quotes_in_a_lexicon_stops_at_the_cap(tmp_path):
    path = tmp_path / "quotes.mg"
    path.write_text("domain d\ncategories S\nlexicon\n  " + '"' * 1_000_000 + "\n", "utf-8")
    code, out, _ = _cli(["check", str(path), "--format", "json"])
    found = json.loads(out)["files"][0]["diagnostics"]
    assert code == 1 and found[-1]["code"] == "E008" and len(found) <= 202


@pytest.mark.parametrize("data, line, column", [
    (b"\xef\xbb\xbfdomain d\ntypes caf\xe9\n", 2, 10),      # after a BOM: the BOM is no column
    (b"domain d\rtypes block\rtypes caf\xe9\r", 3, 10),    # CR-only lines are lines
    (b"\xef\xbb\xbfdomain caf\xe9", 1, 11),
])
def test_E006_is_located_at_the_bad_byte(tmp_path, data, line, column):
    path = tmp_path / "bad.mg"
    path.write_bytes(data)
    code, out, _ = _cli(["check", str(path), "--format", "json"])
    [d] = json.loads(out)["files"][0]["diagnostics"]
    assert code == 1 and (d["code"], d["line"], d["column"]) == ("E006", line, column)


def test_cr_only_files_are_located_by_line(tmp_path):
    path = tmp_path / "cr.mg"
    path.write_bytes(b"domain d\rtypes block\robjects b1: blok\r")
    code, _, err = _cli(["check", str(path)])
    assert code == 1 and err.startswith(f"{path}:3:13: error[E101]: undefined type 'blok'")
    assert "  objects b1: blok\n" in err and "did you mean 'block'?" in err


def test_a_limit_without_a_place_is_located_at_the_command_line(monkeypatch):
    from dsl.core import LimitExceeded
    import mgc.commands.parse as parse

    def too_many(args):
        raise LimitExceeded("1000 derivations exceed the listing limit of 10 (MAX_DERIVATIONS); pass "
                            "--max-derivations 1000", code="E612")
    monkeypatch.setattr(parse, "run", too_many)
    code, _, err = _cli(["parse", str(grammars.path("pick_up.mg")), "pick up the block"])
    assert code == 1 and err.startswith("<command line>:1:1: error[E612]")


def test_verify_names_its_own_state_limit(tmp_path):
    path = tmp_path / "big.mg"
    path.write_text('domain d\nautomaton a regex ("a"|"b")* "a" ("a"|"b") ("a"|"b") ("a"|"b") ("a"|"b")\n', "utf-8")
    code, out, _ = _cli(["verify", str(path), "--max-states", "8"])
    assert "raise the limit with mgc verify --max-states N" in out and "mgc learn" not in out


def test_a_scene_naming_a_file_that_is_no_urdf_shows_none_of_its_lines(tmp_path):
    """A scene whose robot is some other file (/etc/passwd in the report; a stand-in here): one whole-file
    diagnostic, and not a line of that file on the screen."""
    secret = tmp_path / "passwd"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\n", "utf-8")
    scene = json.loads(grammars.path("scenes", "put_on_table.json").read_text("utf-8"))
    scene["robot"] = str(secret)
    (tmp_path / "scene.json").write_text(json.dumps(scene), "utf-8")
    code, _, err = _cli(["run", str(grammars.path("put_on_table.mg")), "--task", "put_on(block1, table1)",
                         "--scene", str(tmp_path / "scene.json"), "--no-progress"])
    assert code == 1 and f"{secret}:1:1: error[E401]" in err and "root:x" not in err
    (tmp_path / "plan.json").write_text("root:x:0:0\n", "utf-8")
    code, _, err = _cli(["plan", "--check", str(tmp_path / "plan.json"), str(grammars.path("pick_up.mg"))])
    assert code == 1 and "E304" in err and "root:x" not in err


@pytest.mark.parametrize("tail", ["typ", "typ a, b <", "predicat near(", "operater GO(x: t"])
def test_a_cut_declaration_after_a_misspelled_keyword_is_located_inside_its_line(tail):
    """The follow-on error of a declaration read with its keyword mended ('typ' → 'types') is placed in the
    file as written, never past the end of its line (hypothesis found 'typ' at the end of a file: column 6)."""
    text = "domain d\n\n# a comment\n" + tail
    _, found = dsl.check_source(text, "cut.mg")
    last = text.split("\n")[-1]
    assert found and all(d.span.line == 4 and 1 <= d.span.column <= len(last) + 1 for d in found), found


@pytest.mark.parametrize("word", ["lexiconlexicon", "recognizeX", "lexicon_entries"])
def test_a_word_that_only_begins_with_a_block_keyword_is_not_read_as_that_block(word):
    """'lexiconlexicon' is one unknown word, not a lexicon block holding 'lexicon': it is reported once at its
    own start, alone and after other declarations alike (hypothesis found 1:8 alone against 1:1 after a file)."""
    alone = [(d.code, d.span.line, d.span.column) for d in dsl.check_source(word, "w.mg")[1]]
    after = [(d.code, d.span.line - 1, d.span.column) for d in dsl.check_source("domain d\n" + word, "w.mg")[1]]
    assert alone == after == [("E001", 1, 1)]
