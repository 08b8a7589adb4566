"""Studies: a TOML study file run end to end (designs, model runs, surrogates, statistics).

:func:`load_study` reads and validates a study file, :func:`build_plan` checks it against
its model and draws its designs, :func:`run_study` runs it into an output directory; see
``docs/studies.md`` for every field and ``docs/architecture.md`` for the modules.
"""

from __future__ import annotations

from uqcore.study.config import StudyConfig, load_study, parse_study
from uqcore.study.plan import StudyPlan, build_plan
from uqcore.study.runner import StudyFailedError, run_plan, run_study

__all__ = [
    "StudyConfig",
    "StudyFailedError",
    "StudyPlan",
    "build_plan",
    "load_study",
    "parse_study",
    "run_plan",
    "run_study",
]
