"""Verdicts on the survivors of ``python benchmarks/mutation.py`` (read into results/mutation/).

Each entry of ``VERDICTS`` gives one reason for the mutants it lists (mutmut's names):
``"equivalent"``: the mutants cannot change behaviour, ``why`` says why; ``"open"``: real gaps
that no test closes yet, ``why`` says what test would. A survivor without a verdict is reported
as open. Mutant numbers follow the source: after a change to a function in scope, check its
verdicts again (the report flags a verdict whose mutant was killed or no longer exists).
"""

from __future__ import annotations

VERDICTS: list[dict[str, object]] = []
