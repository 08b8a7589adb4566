"""Full-model evaluation of a study through its evaluation store, in fixed batches.

Every full-model run goes through the :class:`~uqcore.store.EvaluationStore`: the unique
points of a stage are cut every ``batch_size`` and only the batches with points the store
lacks are sent to the executor, so a resumed run evaluates exactly what a killed run left
unfinished and recomputes nothing.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from uqcore.executors import Executor
from uqcore.store import EvaluationStore, StoredEvaluation, evaluation_keys
from uqcore.study.plan import StudyPlan
from uqcore.study.progress import Progress


@dataclass(frozen=True)
class Evaluation:
    """Full-model results of one stage: outputs per row (NaN where failed) and failures.

    ``compute_seconds`` (the model's own time for the unique points, stored with each
    point) and ``wall_seconds`` are timings; everything else is deterministic.
    """

    outputs: dict[str, NDArray[np.float64]]
    failures: dict[int, str]
    n_unique: int
    n_computed: int
    compute_seconds: float
    wall_seconds: float
    returned: frozenset[str] = field(default_factory=frozenset)

    @property
    def n(self) -> int:
        """Number of rows."""
        return len(next(iter(self.outputs.values()))) if self.outputs else 0

    @property
    def ok(self) -> NDArray[np.bool_]:
        """Rows whose run did not fail."""
        mask = np.ones(self.n, dtype=bool)
        if self.failures:
            mask[list(self.failures)] = False
        return mask


@dataclass(frozen=True, eq=False)
class Evaluator:
    """The full model of a plan behind its store, run on an executor."""

    plan: StudyPlan
    store: EvaluationStore
    executor: Executor
    progress: Progress

    def design(self, x: NDArray[np.float64], fixed: Mapping[str, float], label: str) -> Evaluation:
        """Evaluate the design ``x`` at ``fixed``, reusing stored results."""
        return self.inputs(self.plan.inputs(x, fixed), label)

    def prefetch_training(self) -> Evaluation | None:
        """Evaluate the mean points and training designs of every case in one pass.

        A batched model costs far less per sample in one call of all cases' few training
        runs than in one small call per case; the results land in the store, so each case
        then finds its runs there, with the compute time per run of that shared batch.
        """
        plan = self.plan
        designs = [d.x for d in plan.designs]
        if plan.study.outputs.deterministic:
            designs.insert(0, plan.mean_point)
        parts = [plan.inputs(x, case.fixed) for case in plan.cases for x in designs]
        if not parts:
            return None
        inputs = {name: np.concatenate([part[name] for part in parts]) for name in parts[0]}
        return self.inputs(inputs, "training designs of all cases")

    def inputs(self, inputs: Mapping[str, NDArray[np.float64]], label: str) -> Evaluation:
        """Evaluate model ``inputs`` (name -> array), reusing stored results."""
        plan = self.plan
        model, spec = plan.model, plan.spec
        batch_size = plan.study.run.batch_size
        start = time.perf_counter()
        prepared = model.prepare_inputs(inputs)
        keys = evaluation_keys(spec.name, model.cache_key(), prepared)
        first: dict[str, int] = {}
        for row, key in enumerate(keys):
            first.setdefault(key, row)
        unique = list(first)
        known: dict[str, StoredEvaluation] = self.store.get(unique)
        tasks: list[tuple[list[str], list[int]]] = []
        for s in range(0, len(unique), batch_size):
            missing = [k for k in unique[s : s + batch_size] if k not in known]
            if missing:
                tasks.append((missing, [first[k] for k in missing]))
        batches = [{n: a[rows] for n, a in prepared.items()} for _, rows in tasks]
        n_computed = sum(len(k) for k, _ in tasks)
        advance = self.progress.task(label, len(unique)) if n_computed else (lambda n: None)
        advance(len(unique) - n_computed)
        for i, res in self.executor.run(spec, batches):
            bkeys, _ = tasks[i]
            for name, value in res.outputs.items():
                if value.shape != (len(bkeys),):
                    raise RuntimeError(
                        f"model {spec.name!r} returned {name} of shape {value.shape} for "
                        f"{len(bkeys)} samples; the study runner needs one number per sample"
                    )
            self.store.put(
                spec.name,
                model.cache_key(),
                bkeys,
                batches[i],
                res.outputs,
                res.failures,
                res.seconds,
            )
            per = res.seconds / max(len(bkeys), 1)
            for j, key in enumerate(bkeys):
                outs = {name: float(v[j]) for name, v in res.outputs.items()}
                known[key] = StoredEvaluation(outs, res.failures.get(j), per)
            advance(len(bkeys))
        outputs = {
            name: np.array([known[k].outputs.get(name, np.nan) for k in keys], dtype=float)
            for name in model.output_names()
        }
        failures = {row: known[k].failure for row, k in enumerate(keys) if known[k].failure}
        returned: set[str] = set()
        for k in unique:
            returned.update(known[k].outputs)
        return Evaluation(
            outputs=outputs,
            failures=failures,  # type: ignore[arg-type]
            n_unique=len(unique),
            n_computed=n_computed,
            compute_seconds=float(sum(known[k].seconds for k in unique)),
            wall_seconds=time.perf_counter() - start,
            returned=frozenset(returned),
        )
