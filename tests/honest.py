"""Honest negatives that pin their figures (docs/design.md section 11).

A claim that does not reproduce is a ``pytest.mark.xfail(strict=True, raises=AssertionError)``
whose body first pins the measured figure with :func:`pin`, then asserts the claim:

* the claim still fails as measured: the final ``assert`` raises ``AssertionError``, the
  expected failure (xfailed);
* the claim starts to hold: the test passes, which a strict xfail reports as a failure
  (XPASS(strict));
* the figure drifts, in either direction, away from the documented one: :func:`pin`
  raises :class:`FigureDrift`, which is *not* an ``AssertionError``, so the xfail does not
  absorb it and the test fails (as does any other error: a ``KeyError`` from a renamed
  column, a ``TypeError``...).

One test per claim keeps the figure next to the reason string that documents it (the
reason is built from the same numbers), instead of a second passing test that pins it.
"""

from __future__ import annotations


class FigureDrift(Exception):
    """A measured figure left its documented interval (deliberately not an AssertionError)."""


def pin(what: str, value, lo, hi=None) -> None:
    """Raise :class:`FigureDrift` unless ``lo <= value <= hi`` (``value == lo`` when ``hi`` is None)."""
    hi = lo if hi is None else hi
    if value is None or not lo <= value <= hi:
        raise FigureDrift(f"{what}: measured {value!r}, documented {lo!r}" + ("" if hi == lo else f" to {hi!r}")
                          + " (update the figure and its reason string together)")
