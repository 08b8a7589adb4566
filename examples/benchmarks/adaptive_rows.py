"""Adaptive-design rows that several benchmarks run: ``(label, surrogate, params)``.

``bench_adaptive_analytic.py`` (curved boundary), ``bench_adaptive_bend.py`` (2-D) and
``bench_adaptive_heldout.py`` (2-D) import them, so that a row of one label is the same
method in every table.
"""

from __future__ import annotations

#: The classifier change surface with "auto" and the exceedance acquisition, under the
#: version-space committee: alone, filling a short region first, and filling it where
#: no committee member disputes it; and filling first with the boundary the region-2
#: fit's level set where it separates the runs (``branch_level``).
_VERSION_SPACE = {
    "boundary": "classifier",
    "boundary_estimate": "midpoint",
    "region2_model": "auto",
    "acquisition": "exceedance",
    "committee": "version-space",
}
_LABEL = "change-surface classifier (midpoint, region 2 auto, exceedance, version space"
VERSION_SPACE_ROWS = [
    (_LABEL + ")", "change-surface", dict(_VERSION_SPACE)),
    (_LABEL + ", fill first)", "change-surface", _VERSION_SPACE | {"fill_below": 1.0}),
    (
        _LABEL + ", fill first, undisputed)",
        "change-surface",
        _VERSION_SPACE | {"fill_below": 1.0, "fill_pool": "undisputed"},
    ),
    (
        _LABEL + ", fill first, branch level)",
        "change-surface",
        _VERSION_SPACE | {"fill_below": 1.0, "branch_level": True},
    ),
]

#: ``--interval KEY=VALUE``: surrogate parameters set after the final fit, for
#: ``statistic_intervals`` only (an option that does not change ``fit`` or ``suggest``),
#: so that a ``--cache`` replay remeasures the interval on the same designs and fits.
INTERVAL_PARAMS: dict = {}


def parse_interval(pairs: list[str]) -> dict:
    """``["extrapolation_bound=true"]`` -> ``{"extrapolation_bound": True}`` (JSON values,
    else the string), stored in :data:`INTERVAL_PARAMS`."""
    import json

    for pair in pairs:
        key, _, value = pair.partition("=")
        try:
            INTERVAL_PARAMS[key] = json.loads(value)
        except json.JSONDecodeError:
            INTERVAL_PARAMS[key] = value
    return INTERVAL_PARAMS


def for_interval(surrogate):
    """The fitted ``surrogate`` with :data:`INTERVAL_PARAMS` set (no refit)."""
    if INTERVAL_PARAMS:
        surrogate.set_params(**INTERVAL_PARAMS)
    return surrogate


#: The best 2-D row (fill first, branch level) with the single-index region-2 model:
#: offered to "auto" ("auto-index") and alone ("index"; the polynomial where region 2
#: has fewer than 3 runs per input).
_INDEX_LABEL = "change-surface classifier (midpoint, region 2 {}, exceedance, version space"
INDEX_ROWS = [
    (
        _INDEX_LABEL.format(model) + ", fill first, branch level)",
        "change-surface",
        _VERSION_SPACE | {"fill_below": 1.0, "branch_level": True, "region2_model": model},
    )
    for model in ("auto-index", "index")
]
