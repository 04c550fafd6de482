"""CCG plan recognition (seed 000, Section V.A): observed ground actions → explanations → progress reports.

Public entry points: `Recognizer` (stepping `State` values, one `Report` per observation), `recognize`
(a whole sequence at once) and `derive_recognition` (the recognition lexicon derived from the methods).
"""
from __future__ import annotations

from dsl.recognize.derive import Derivation, derive, derive_recognition, format_recognition
from dsl.recognize.lexicon import Observation
from dsl.recognize.recognizer import BEAM, Completed, Pending, Recognizer, Report, State


def recognize(domain, actions, **options) -> list[Report]:
    """One `Report` after each of `actions` (texts such as ``"GO_TO(block1)"``); options go to `Recognizer`."""
    return Recognizer(domain, **options).run(actions)


__all__ = ["BEAM", "Completed", "Derivation", "Observation", "Pending", "Recognizer", "Report", "State",
           "derive", "derive_recognition", "format_recognition", "recognize"]
