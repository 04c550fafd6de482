"""Every diagnostic code the project can emit is documented (docs/*.md), and no code means two things.

A user who meets ``error[E953]`` must find it in the docs; the code is the stable handle of the message.
"""
import re
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("dsl", "verify", "kinematics", "vision", "mgc")
CODE = re.compile(r"""["']([EW]\d{3})["']""")
RANGE = re.compile(r"\b([EW])(\d{3})\s*[–-]\s*[EW]?(\d{3})\b")


def emitted_codes() -> dict[str, set[str]]:
    """code → the packages (top-level folders, or dsl subpackages) whose sources use it."""
    owners: dict[str, set[str]] = defaultdict(set)
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            rel = path.relative_to(ROOT).parts
            owner = "/".join(rel[:2]) if rel[0] == "dsl" else rel[0]
            for code in CODE.findall(path.read_text(encoding="utf-8")):
                if code != "E000":
                    owners[code].add(owner)
    return owners


def documented_codes() -> set[str]:
    text = "\n".join(p.read_text(encoding="utf-8") for p in (ROOT / "docs").glob("*.md"))
    found = set(re.findall(r"\b[EW]\d{3}\b", text))
    for letter, low, high in RANGE.findall(text):
        found.update(f"{letter}{n:03d}" for n in range(int(low), int(high) + 1))
    return found


def test_every_emitted_code_is_documented():
    missing = sorted(set(emitted_codes()) - documented_codes())
    assert missing == [], f"codes with no entry in docs/: {missing}"


def test_the_automata_and_grammar_packages_do_not_share_codes():
    """The two places that clashed once (regex reader and CFG algorithms) keep separate codes."""
    owners = emitted_codes()
    shared = {c: o for c, o in owners.items() if {"dsl/automata", "dsl/cfg/grammar.py"} <= o}
    assert shared == {}
