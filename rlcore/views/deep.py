"""The Deep traces view's figures: the stored (or the user's newer) Fig 6.7 / 6.8 curves."""

from __future__ import annotations

from ..errors import InputError


def figures() -> dict:
    """The Deep traces page's stored curves (:func:`rlcore.studies.ch6_deep.stored_figures`): every
    game and step size (``deep_curves``) and each game at its best step size (``deep_curves_best``)."""
    from ..studies.ch6_deep import stored_figures

    stored = stored_figures()
    if not stored:
        raise InputError("No stored deep run: python -m rlcore reproduce fig6.7 writes one to your cache.")
    return {key: fig for key, (_, fig, _) in stored.items()}


def figure(view, key: str):
    return figures()[key]
