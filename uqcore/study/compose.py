"""The command line's composition of a study: a study file, flags and overrides.

``uq run`` builds its study from an optional TOML file, the composition flags
(``--model``, ``--random``, ``--fixed``, ``--mc``, ...) and ``-O FIELD=VALUE`` overrides,
in that order; :func:`compose_study` is that composition as a library function, so the
command line stays a thin layer and the composition can be tested without it. The command
line parses its ``KEY=VALUE`` flags; this module receives their values.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from uqcore.errors import UQInputError
from uqcore.study.config import StudyConfig


def compose_study(
    study: Path | None,
    *,
    model: str | None = None,
    options: Mapping[str, Any] | None = None,
    random: list[str] | None = None,
    fixed: Mapping[str, Any] | None = None,
    design: str | None = None,
    design_size: int | None = None,
    design_seed: int | None = None,
    surrogate: list[str] | None = None,
    mc: int | None = None,
    mc_seed: int | None = None,
    mc_sampler: str | None = None,
    reference: bool | None = None,
    level: list[float] | None = None,
    output: list[str] | None = None,
    override: list[str] | None = None,
) -> StudyConfig:
    """Build a study from an optional file, the composition flags and the overrides.

    ``options`` are model options (name -> value), ``random`` items ``NAME=SPEC``
    (``normal:MEAN:STD``, ...), ``fixed`` input values (name -> number, or a list of
    numbers to sweep), ``override`` items ``FIELD=VALUE`` applied last.
    """
    from uqcore.study.config import apply_override, parse_study, read_toml

    raw: dict[str, Any] = read_toml(study) if study is not None else {}
    if model is None and "model" not in raw:
        raise UQInputError("model.name", "missing", "give STUDY.toml or --model NAME")
    m = raw.setdefault("model", {})
    if model is not None:
        m["name"] = model
    if options:
        m.setdefault("options", {}).update(options)
    if random:
        from uqcore.study.config import split_assignment

        table = raw.setdefault("random", {})
        for item in random:
            key, value = split_assignment(item, "--random")
            table[key] = value
    if fixed:
        raw.setdefault("fixed", {}).update(fixed)
    if design is not None:
        raw.setdefault("design", {})["sampler"] = design
    if design_size is not None:
        raw.setdefault("design", {})["size"] = design_size
    if design_seed is not None:
        raw.setdefault("design", {})["seed"] = design_seed
    if surrogate:
        raw["surrogate"] = [{"name": s} for s in surrogate]
    mc_tbl = raw.setdefault("monte_carlo", {})
    setting: Any
    for key, setting in (
        ("size", mc),
        ("seed", mc_seed),
        ("sampler", mc_sampler),
        ("reference", reference),
    ):
        if setting is not None:
            mc_tbl[key] = setting
    if level:
        raw.setdefault("outputs", {})["levels"] = list(level)
    if output:
        raw.setdefault("outputs", {})["names"] = list(output)
    for item in override or []:
        apply_override(raw, item)
    return parse_study(raw)
