"""Longest common subsequence of phase transfer sequences and the PTS sub-goal index.

Eq. (7) of the phase transfer sequence paper scores the current trial by how much of the reference
phase transfer sequence (PTS) ``O_r`` it has reproduced so far::

    g^P = |LCS(O_r, O_c(t_s))| / |O_r|

where ``O_c(t_s)`` is the PTS of the current trial's trace up to the current time ``t_s`` and
``|O|`` is the number of labels in ``O``. A PTS is a list of sensor labels (``"0"``..``"8"``,
``"a"``, ``"b"`` in the paper's Table I, but any strings here, including multi-character ones).

What is hand-written and why
----------------------------
Nothing algorithmic: the LCS length comes from rapidfuzz's bit-parallel ``LCSseq`` (C++, O(n*m/64)).
rapidfuzz compares strings character by character, so labels are first mapped to one character
each (an exact, collision-free code, unlike hashing multi-character labels); labels that occur in
only one of the two sequences can never be matched and all share one extra code.
"""

from __future__ import annotations

from collections.abc import Sequence

from rapidfuzz.distance import LCSseq

__all__ = ["LabelCoder", "g_pts", "lcs_length"]

# Private-use code points: far from surrogates, one Python str character each.
_CODE_BASE = 0xE000
_MAX_LABELS = 0xF8FF - _CODE_BASE


def _check_labels(seq: object, name: str) -> Sequence[str]:
    if isinstance(seq, str):
        raise TypeError(
            f"{name} must be a sequence of labels such as ['0', 'a', '10'], not a str "
            f"({seq!r}); wrap single-character labels with list()"
        )
    try:
        return list(seq)  # type: ignore[call-overload]
    except TypeError:
        raise TypeError(f"{name} must be a sequence of labels, got {type(seq).__name__}") from None


class LabelCoder:
    """Map the labels of a fixed reference PTS to one character each, for rapidfuzz.

    Labels absent from the reference all map to one extra character, which cannot match anything
    in the encoded reference, so ``LCSseq.similarity(coder.reference, coder.encode(current))`` is
    the exact LCS length.

    Parameters
    ----------
    reference : sequence of str
        The reference PTS ``O_r``.

    Example
    -------
    >>> coder = LabelCoder(["10", "2", "10"])
    >>> coder.lcs(["2", "x", "10"])
    2
    """

    def __init__(self, reference: Sequence[str]) -> None:
        ref = _check_labels(reference, "reference")
        self._codes: dict[str, str] = {}
        for label in ref:
            if label not in self._codes:
                if len(self._codes) >= _MAX_LABELS:
                    raise ValueError(f"at most {_MAX_LABELS} distinct labels are supported")
                self._codes[label] = chr(_CODE_BASE + len(self._codes))
        self._other = chr(_CODE_BASE + len(self._codes))
        self.reference = "".join(self._codes[label] for label in ref)

    def encode(self, labels: Sequence[str]) -> str:
        """Encode a label sequence with the reference's code (unknown labels -> one filler)."""
        codes, other = self._codes, self._other
        return "".join([codes.get(label, other) for label in labels])

    def lcs(self, current: Sequence[str]) -> int:
        """LCS length between the reference and ``current``."""
        return int(LCSseq.similarity(self.reference, self.encode(current)))


def lcs_length(a: Sequence[str], b: Sequence[str]) -> int:
    """Length of the longest common subsequence of two label sequences.

    Parameters
    ----------
    a, b : sequence of str
        Label sequences (e.g. phase transfer sequences). Labels may be multi-character strings;
        a bare ``str`` is rejected because it is ambiguous (one label or one label per character?).

    Returns
    -------
    int
        ``|LCS(a, b)|``: symmetric, at most ``min(len(a), len(b))``, ``len(a)`` when ``a == b``.
    """
    a = _check_labels(a, "a")
    b = _check_labels(b, "b")
    return LabelCoder(a).lcs(b)


def g_pts(reference: Sequence[str], current: Sequence[str]) -> float:
    """PTS sub-goal index of Eq. (7): ``|LCS(O_r, O_c)| / |O_r|``.

    Parameters
    ----------
    reference : sequence of str
        The reference phase transfer sequence ``O_r``.
    current : sequence of str
        The current trial's phase transfer sequence so far ``O_c(t_s)``.

    Returns
    -------
    float
        In ``[0, 1]``: the fraction of the reference's phase transitions reproduced, in order.
        An empty reference carries no phase transitions to reproduce, so it gives no sub-goal
        reward: ``g_pts([], current) == 0.0`` for every ``current`` (the ratio 0/0 is not taken as
        a vacuous 1, which would pay every trial the full sub-goal reward for nothing).
    """
    ref = _check_labels(reference, "reference")
    if not ref:
        return 0.0
    return lcs_length(ref, current) / len(ref)
