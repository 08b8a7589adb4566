"""Random input parameters on :mod:`scipy.stats`, and the coordinates surrogates use.

A :class:`RandomParameter` is a name plus a frozen scipy distribution. Samplers work in
the unit hypercube or in standard-normal space and map to physical values through
:meth:`RandomParameter.from_unit` and :meth:`RandomParameter.from_standard_normal`; the
latter is exactly ``mean + std * z`` for a Normal parameter, as in the paper's eq. (19).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import stats

from uqcore.errors import UQInputError

DISTRIBUTIONS = ("normal", "truncnormal", "uniform", "lognormal")


@dataclass(frozen=True)
class RandomParameter:
    """A named random input.

    Parameters
    ----------
    name
        Input name of the model (``"thickness"``).
    distribution
        One of ``normal`` (mean, std), ``truncnormal`` (mean, std, lower, upper),
        ``uniform`` (lower, upper), ``lognormal`` (mean, std of the variable itself).
    params
        The distribution's parameters as named above.
    """

    name: str
    distribution: str
    params: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        field_ = f"random.{self.name}"
        if self.distribution not in DISTRIBUTIONS:
            raise UQInputError(
                f"{field_}.distribution",
                f"unknown distribution {self.distribution!r}",
                f"use one of {', '.join(DISTRIBUTIONS)}",
            )
        required = {
            "normal": ("mean", "std"),
            "truncnormal": ("mean", "std", "lower", "upper"),
            "uniform": ("lower", "upper"),
            "lognormal": ("mean", "std"),
        }[self.distribution]
        for key in required:
            if key not in self.params:
                raise UQInputError(
                    f"{field_}.{key}",
                    "missing",
                    f"a {self.distribution} needs {', '.join(required)}",
                )
            value = self.params[key]
            if not isinstance(value, (int, float)) or not np.isfinite(value):
                raise UQInputError(f"{field_}.{key}", f"must be a finite number, got {value!r}")
        extra = set(self.params) - set(required)
        if extra:
            raise UQInputError(
                f"{field_}.{sorted(extra)[0]}",
                "unknown parameter",
                f"a {self.distribution} takes {', '.join(required)}",
            )
        if "std" in self.params and self.params["std"] <= 0:
            raise UQInputError(
                f"{field_}.std",
                f"must be positive, got {self.params['std']}",
                "give a standard deviation > 0",
            )
        if "lower" in self.params and self.params["upper"] <= self.params["lower"]:
            raise UQInputError(f"{field_}.upper", "must be greater than lower")
        if self.distribution == "lognormal" and self.params["mean"] <= 0:
            raise UQInputError(f"{field_}.mean", "a lognormal needs a positive mean")

    # -- distribution --------------------------------------------------------------------
    @property
    def dist(self) -> Any:
        """The frozen :mod:`scipy.stats` distribution."""
        p = self.params
        if self.distribution == "normal":
            return stats.norm(loc=p["mean"], scale=p["std"])
        if self.distribution == "truncnormal":
            a = (p["lower"] - p["mean"]) / p["std"]
            b = (p["upper"] - p["mean"]) / p["std"]
            return stats.truncnorm(a, b, loc=p["mean"], scale=p["std"])
        if self.distribution == "uniform":
            return stats.uniform(loc=p["lower"], scale=p["upper"] - p["lower"])
        # lognormal given by the mean and std of the variable itself
        m, s = p["mean"], p["std"]
        sigma2 = np.log1p((s / m) ** 2)
        return stats.lognorm(s=np.sqrt(sigma2), scale=m / np.sqrt(1.0 + (s / m) ** 2))

    @property
    def mean(self) -> float:
        return float(self.dist.mean())

    @property
    def std(self) -> float:
        return float(self.dist.std())

    def support(self) -> tuple[float, float]:
        lo, hi = self.dist.support()
        return float(lo), float(hi)

    # -- mappings ------------------------------------------------------------------------
    def from_unit(self, u: ArrayLike) -> NDArray[np.float64]:
        """Map points of (0, 1) to physical values by the inverse CDF."""
        return np.asarray(self.dist.ppf(np.asarray(u, dtype=float)), dtype=float)

    def from_standard_normal(self, z: ArrayLike) -> NDArray[np.float64]:
        """Map standard-normal deviates to physical values.

        Exactly ``mean + std * z`` for a Normal (eq. 19 of Attar & Dowell); the
        probability-integral transform ``F^{-1}(Phi(z))`` otherwise.
        """
        z = np.asarray(z, dtype=float)
        if self.distribution == "normal":
            return self.params["mean"] + self.params["std"] * z
        return self.from_unit(stats.norm.cdf(z))

    def normalized(self, x: ArrayLike) -> NDArray[np.float64]:
        """Mean-normalized coordinate ``x / mean`` (the paper's x-tilde)."""
        return np.asarray(x, dtype=float) / self.mean

    def standardized(self, x: ArrayLike) -> NDArray[np.float64]:
        """Standardized coordinate ``(x - mean) / std``."""
        return (np.asarray(x, dtype=float) - self.mean) / self.std

    def from_standardized(self, s: ArrayLike) -> NDArray[np.float64]:
        """Inverse of :meth:`standardized`."""
        return self.mean + self.std * np.asarray(s, dtype=float)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "distribution": self.distribution, **self.params}


def parse_parameter(name: str, spec: str | dict[str, Any]) -> RandomParameter:
    """Build a parameter from a study-file table or a CLI string.

    ``"normal:0.0016:0.00008"``, ``"uniform:0:1"``, ``"truncnormal:m:s:lo:hi"``, or a table
    ``{distribution = "normal", mean = 0.0016, std = 0.00008}``.
    """
    if isinstance(spec, str):
        kind, *values = spec.split(":")
        keys = {
            "normal": ("mean", "std"),
            "truncnormal": ("mean", "std", "lower", "upper"),
            "uniform": ("lower", "upper"),
            "lognormal": ("mean", "std"),
        }.get(kind)
        if keys is None:
            raise UQInputError(
                f"random.{name}",
                f"unknown distribution {kind!r}",
                f"use one of {', '.join(DISTRIBUTIONS)}",
            )
        if len(values) != len(keys):
            raise UQInputError(
                f"random.{name}",
                f"{kind} needs {len(keys)} numbers",
                f"write {kind}:{':'.join(keys)}",
            )
        try:
            numbers = [float(v) for v in values]
        except ValueError:
            raise UQInputError(f"random.{name}", f"not a number in {spec!r}") from None
        return RandomParameter(name, kind, dict(zip(keys, numbers)))
    if not isinstance(spec, dict):
        raise UQInputError(f"random.{name}", "must be a table or a 'normal:mean:std' string")
    spec = dict(spec)
    kind = spec.pop("distribution", None)
    if kind is None:
        raise UQInputError(
            f"random.{name}.distribution", "missing", f"use one of {', '.join(DISTRIBUTIONS)}"
        )
    params = {}
    for key, value in spec.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise UQInputError(f"random.{name}.{key}", f"must be a number, got {value!r}")
        params[key] = float(value)
    return RandomParameter(name, kind, params)
