"""CCG plan recognition (seed 000, Section V.A): observed ground actions → explanations → progress reports.

Public entry points: `Recognizer` (stepping `State` values, one `Report` per observation), `recognize`
(a whole sequence at once) and `derive_recognition` (the recognition lexicon derived from the methods).

Public names:

- `BEAM`: Most explanations kept after each observation (the most probable ones)
- `Completed`: a task completed in some explanation, with its probability
- `Derivation`: The derived lexicon and the warnings for the methods it cannot express
- `Observation`: One observed ground action ``GO_TO(block1)``
- `Pending`: a goal started and incomplete in some explanation: probability, what it lacks, what may come next
- `Recognizer`: Plan recognition over one domain's recognition lexicon
- `Report`: What the recognizer says after one observation (the `--format json` object of `mgc recognize`)
- `State`: The recognizer's state after some observations
- `derive`: Derive the recognition lexicon
- `derive_recognition`: The recognition lexicon derived from `domain`'s methods (see `derive` for the warnings)
- `format_recognition`: The lexicon as a `recognize` block, one entry per line (what `mgc compile` shows)
- `recognize`: One `Report` after each of `actions` (texts such as ``"GO_TO(block1)"``)
"""
from __future__ import annotations

from .derivation import Derivation, derive, derive_recognition, format_recognition
from .lexicon import Observation
from .recognizer import BEAM, recognize, Recognizer, State
from .report import Completed, Pending, Report

__all__ = [
    "BEAM", "Completed", "Derivation", "derive", "derive_recognition", "format_recognition",
    "Observation", "Pending", "recognize", "Recognizer", "Report", "State",
]
