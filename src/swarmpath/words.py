"""Counted words for summaries and pages: ``1 scenario``, ``3 scenarios``.

Standard library only, so that the command line's summaries can use it without importing
anything heavy.
"""

from __future__ import annotations

__all__ = ["plural", "noun", "HEADING_ADAPT_WORDS", "HEADING_ADAPT_EXPLAINED", "heading_adapt_phrase"]

_IRREGULAR = {"its": "their", "is": "are", "was": "were", "has": "have"}


def noun(n: int, one: str, many: "str | None" = None) -> str:
    """``one`` for ``n == 1``, else ``many`` (default: ``one + "s"``, or the plural of a few
    small words such as "its" -> "their")."""
    if n == 1:
        return one
    return many if many is not None else _IRREGULAR.get(one, one + "s")


def plural(n: int, one: str, many: "str | None" = None) -> str:
    """``"1 run"``, ``"0 runs"``, ``"12 runs"``: the count and the word it takes."""
    return f"{n} {noun(n, one, many)}"


# IDWA's two readings of the paper's adaptive heading weight (docs/model.md §4.4), in words:
# "sentence" (the default) follows the paper's sentence, "formula" its printed formula.
HEADING_ADAPT_WORDS = {
    "sentence": "heading weighs most in open air",
    "formula": "heading weighs least in open air",
}
HEADING_ADAPT_EXPLAINED = {
    "sentence": "sentence: IDWA weighs the heading most where the air around the drone is clear, as the "
                "paper's sentence says (alpha1 = alpha (1 - a_obs / a + mu)); the paper's printed formula, "
                "alpha (a_obs / a + mu), is the other reading, 'formula' (docs/model.md §4.4)",
    "formula": "formula: IDWA weighs the heading least where the air around the drone is clear, as the "
               "paper's printed formula has it (alpha1 = alpha (a_obs / a + mu)), against its sentence, "
               "the default reading 'sentence' (docs/model.md §4.4)",
}


def heading_adapt_phrase(reading: "str | None", long: bool = False) -> str:
    """What ``idwa (sentence)`` / ``idwa (formula)`` means: a short phrase, or with ``long`` a
    sentence for a tooltip ("" for none)."""
    if not reading:
        return ""
    return (HEADING_ADAPT_EXPLAINED if long else HEADING_ADAPT_WORDS).get(reading, reading)
