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


def _parse_pairs(pairs: list[str], into: dict) -> dict:
    """``["extrapolation_bound=true"]`` -> ``{"extrapolation_bound": True}`` (JSON values,
    else the string), stored in ``into``."""
    import json

    for pair in pairs:
        key, _, value = pair.partition("=")
        try:
            into[key] = json.loads(value)
        except json.JSONDecodeError:
            into[key] = value
    return into


def parse_interval(pairs: list[str]) -> dict:
    """``--interval`` pairs, stored in :data:`INTERVAL_PARAMS`."""
    return _parse_pairs(pairs, INTERVAL_PARAMS)


def for_interval(surrogate):
    """The fitted ``surrogate`` with :data:`INTERVAL_PARAMS` set (no refit)."""
    if INTERVAL_PARAMS:
        surrogate.set_params(**INTERVAL_PARAMS)
    return surrogate


#: ``--refit KEY=VALUE``: surrogate parameters that replace the row's own for the final
#: fit (and its interval) only. The row's final designs are read from ``--cache`` as they
#: are (found by the row's own label and parameters) and never chosen again, so one
#: row's designs can be refitted with, e.g., another ``region2_model``.
REFIT_PARAMS: dict = {}


def parse_refit(pairs: list[str], cache: str | None) -> dict:
    """``--refit`` pairs, stored in :data:`REFIT_PARAMS`; refused without ``--cache``."""
    if pairs and not cache:
        refuse("--refit needs --cache DIR: the designs refitted are the cached ones")
    return _parse_pairs(pairs, REFIT_PARAMS)


def refit_params(params: dict) -> dict:
    """The parameters of the final fit: the row's ``params`` updated by ``--refit``."""
    return params | REFIT_PARAMS


def refit_label(label: str) -> str:
    """The row's label, marked as a refit of its cached designs when ``--refit`` is set."""
    if not REFIT_PARAMS:
        return label
    return label + " refit with " + ", ".join(f"{k}={v}" for k, v in REFIT_PARAMS.items())


def check_refit(cached: bool, what: str) -> None:
    """Refuse (one line, exit 2) a ``--refit`` of a design that is not in the cache."""
    if REFIT_PARAMS and not cached:
        refuse(
            f"--refit: {what} is not in --cache; run the row once with --cache and "
            "without --refit to keep its designs (no fresh design is chosen in a refit)"
        )


def add_replay_arguments(ap) -> None:
    """The ``--interval`` and ``--refit`` options of the adaptive benchmarks, on ``ap``."""
    ap.add_argument(
        "--interval",
        nargs="*",
        default=[],
        help="KEY=VALUE: surrogate parameters for the interval only, set after the fit",
    )
    ap.add_argument(
        "--refit",
        nargs="*",
        default=[],
        help="KEY=VALUE: the row's cached final designs refitted with its parameters updated",
    )


def parse_replay_arguments(args) -> None:
    """Store the parsed ``--interval`` and ``--refit`` pairs (:func:`add_replay_arguments`)."""
    parse_interval(args.interval)
    parse_refit(args.refit, args.cache)


def final_fit(surrogate, name: str, params: dict, X, y):
    """The row's final fit to ``(X, y)``: ``surrogate`` (the loaded ``name`` with
    ``params``), or with ``--refit`` a fresh one with the updated parameters; with the
    ``--interval`` parameters set after the fit."""
    import uqcore

    if REFIT_PARAMS:
        surrogate = uqcore.load_surrogate(name, **refit_params(params))
    return for_interval(surrogate.fit(X, y))


def refuse(message: str) -> None:
    """Print ``message`` on one line to stderr and exit with status 2."""
    import sys

    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(2)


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
] + [
    # "auto-index" with the classifier's own margin: a start of the score and, with G
    # alone fitted to it, one more candidate (labelled so that "auto-index" matches
    # only the rows above)
    (
        _INDEX_LABEL.format("auto, index, classifier score") + ", fill first, branch level)",
        "change-surface",
        _VERSION_SPACE
        | {"fill_below": 1.0, "branch_level": True, "region2_model": "auto-index-clf"},
    ),
    # the same, its leave-one-out folds refitting the classifier without the left-out
    # run ("auto-index-clf-refit"; labelled so that "classifier score" matches the row above
    # only)
    (
        _INDEX_LABEL.format("auto, index, classifier folds") + ", fill first, branch level)",
        "change-surface",
        _VERSION_SPACE
        | {"fill_below": 1.0, "branch_level": True, "region2_model": "auto-index-clf-refit"},
    ),
]

#: The best 2-D row (fill first, branch level) with a third of the suggested runs on the
#: level contours (``level_share``: every third run of the design, AK-MCS's U on each
#: level weighted by the input density; 1/3 fixed before any measurement, not tuned).
LEVEL_SHARE = 1 / 3
LEVEL_SHARE_ROWS = [
    (
        _LABEL + ", fill first, branch level, level share)",
        "change-surface",
        _VERSION_SPACE | {"fill_below": 1.0, "branch_level": True, "level_share": LEVEL_SHARE},
    ),
    (
        _LABEL + ", fill first, branch level, level share from bisection)",
        "change-surface",
        _VERSION_SPACE
        | {
            "fill_below": 1.0,
            "branch_level": True,
            "level_share": LEVEL_SHARE,
            "level_share_from": "bisection",
        },
    ),
]
