"""The structural substep of the compiled loop, generated for the mode count.

:mod:`uq_deltawing.loop_kernel`'s second kernel (``version = 2``, the default) runs a
structural substep as a few passes over the samples of a tile, each one loop over the
samples whose body is the whole per-sample arithmetic written out for the mode count
``n``: every loop over modes, monomials and state components is unrolled at code
generation, so the loop over samples is the only loop, the compiler vectorizes it (four
samples per AVX2 register) and a sample's state, its derivative and its modal forces stay
in registers instead of going through memory once per term. The passes:

- :func:`deriv`: the derivative ``f(z)`` (the two linear maps, the load and the von
  Karman cubic), for the RK4 starter;
- :func:`predict`: Hamming's predictor and modifier, the derivative at the modified
  value and the first corrector value;
- :func:`correct`: one corrector pass (derivative, convergence test on the modal forces,
  the masked update) for the samples not yet converged;
- :func:`finish`: the final value, its derivative and the shift of the history, in one
  loop.

The formulas are those of :mod:`uq_deltawing.simd_kernel`, in the same order, except the
derivative's sums: the linear maps sum over the modes in order and the cubic force is
``s^2 sum_m coef[m, o] q_r q_s q_t`` (``s^2`` applied once per mode and ``q_r q_s`` shared
between the monomials that have it), so results change in the last bits only. A sample's
arithmetic is lane-wise (no sum across samples), so it does not depend on the batch.

Each function takes a tuple ``dims`` of ``n`` floats whose length carries the mode count
to the compiler (a tuple's length is part of its type): the implementation for ``n`` is
generated on first use and inlined in the caller, which is then cached like any other
compiled function.

Flops of one derivative: ``n (4n + 6)`` linear and load terms, ``n (n + 1)`` for the
``n (n + 1) / 2`` products ``q_r q_s``, one multiply per monomial, ``2 n`` per monomial for
the sums and ``n`` for ``s^2``: 136 for 3 modes (10 monomials), 5050 for 10 (220).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numba
import numpy as np
from numba.extending import overload

from uq_deltawing.hamming import CORRECTOR, FINAL, MODIFIER, PREDICTOR
from uq_deltawing.kernel_common import FASTMATH, TILE

_FM = FASTMATH - {"reassoc"}  # as loop_kernel.LOOP_FASTMATH (no import cycle)

#: Most modes the passes are generated for. The code grows as ``n^4`` (the cubic's
#: ``n_mono x n`` terms, written out in each of the four passes) and so does its compile
#: time: 3 s for one derivative of 3 modes, 20 s for 6 (and no longer vectorized well:
#: 6.4 GFLOP/s against 16 for 3 modes), minutes for 10; above it version 2 runs the
#: run-time loops of :func:`uq_deltawing.loop_kernel.march_chunk` with the derivative of
#: :mod:`uq_deltawing.cubic_kernel` (one blocked product, a fixed code size).
MAX_MODES = 4

#: Row blocks of the tile state ``S`` (rows of TILE samples): 2n rows each, then n rows
#: each, then one row each. All of a substep's per-sample arrays are rows of one flat
#: array indexed with compile-time offsets, so the compiler can prove that the passes'
#: loads and stores do not overlap (separate arrays would need a run-time overlap test per
#: pair, too many for it to vectorize the loop) and needs no wrap-around test per index.
STATE_ROWS = ("Z0", "Z1", "Z2", "Z3", "F0", "F1", "F2", "F3", "PP", "CP", "pz", "base", "zc", "zn",
              "zs", "k1", "k2", "k3", "fk")  # fmt: skip
MODE_ROWS = ("force", "force_old", "G0", "KL", "CL")
SAMPLE_ROWS = ("HS", "GH", "GHU", "S2", "FS", "NP")
#: The history's blocks, each four slots of ``S`` (``F3`` is a free slot: the scheme never
#: reads the fourth derivative back). Logical ``Z{j}`` is slot ``(j + rot) % 4``, ``rot``
#: the passes' run-time rotation: when every live sample takes a substep, :func:`finish`
#: writes the new value into the slot of ``Z3`` (the new ``Z0``) and the loop sets ``rot``
#: to ``(rot + 3) % 4``, which renames the history instead of copying it.
HISTORY = ("Z", "F")
#: Rows of the flag array ``Fl`` (booleans, TILE each).
FLAG_ROWS = ("first", "ham", "act", "done")


def layout(n: int) -> dict[str, int]:
    """First row of each block of ``S`` for ``n`` modes, and ``"rows"``, their total."""
    out, r = {}, 0
    for name in STATE_ROWS:
        out[name], r = r, r + 2 * n
    for name in MODE_ROWS:
        out[name], r = r, r + n
    for name in SAMPLE_ROWS:
        out[name], r = r, r + 1
    out["rows"] = r
    return out


def constants(Dq: np.ndarray, Dv: np.ndarray, coef: np.ndarray) -> np.ndarray:
    """The constant array ``K`` of the passes: ``Dq``, ``Dv`` (n, n) and ``coef``
    (n_mono, n), flattened row by row."""
    return np.concatenate([Dq.ravel(), Dv.ravel(), coef.ravel()])


def deriv_flops(n: int) -> int:
    """Flops of one derivative evaluation of the generated passes for ``n`` modes."""
    mono = n * (n + 1) * (n + 2) // 6
    return n * (4 * n + 6) + n * (n + 1) + mono * (1 + 2 * n) + n


class _Gen:
    """Source lines of one pass for ``n`` modes: ``s(name, i)`` the element of sample
    ``b`` in row ``i`` of block ``name`` of ``S``; ``fl(name)`` its flag."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.lay = layout(n)
        self.pad = "        "
        self.lines: list[str] = []
        self.consts: set[int] = set()
        self.rot = 0
        self.variants: list[tuple[str, list[str]]] = []

    def k(self, j: int) -> str:
        """Constant ``K[j]``, read into a local before the loop over samples: loads of
        ``K`` inside the loop would each need an overlap test against the stores."""
        self.consts.add(j)
        return f"k{j}"

    def s(self, name: str, i: int = 0) -> str:
        if name[0] in HISTORY and name[1:].isdigit():  # the slot of rotation self.rot
            name = f"{name[0]}{(int(name[1:]) + self.rot) % 4}"
        return f"S[{(self.lay[name] + i) * TILE} + b]"

    def variant(self, cond: str) -> None:
        """Close the lines so far as the loop run when ``cond`` holds; start the next."""
        self.variants.append((cond, self.lines))
        self.lines = []

    def fl(self, name: str) -> str:
        return f"Fl[{FLAG_ROWS.index(name) * TILE} + b]"

    def add(self, *lines: str) -> None:
        self.lines += [self.pad + ln for ln in lines]

    def z(self, i: int) -> str:
        """Local of state component i (q then v)."""
        return f"q{i}" if i < self.n else f"v{i - self.n}"

    def f(self, i: int) -> str:
        """Local of derivative component i (v then a)."""
        return f"v{i}" if i < self.n else f"a{i - self.n}"

    def load(self, name: str) -> None:
        self.add(*(f"{self.z(i)} = {self.s(name, i)}" for i in range(2 * self.n)))

    def sample(self) -> None:
        self.add(f"gh = {self.s('GH')}", f"ghu = {self.s('GHU')}", f"s2 = {self.s('S2')}")

    def deriv(self) -> None:
        """Modal forces ``g{o}`` and accelerations ``a{o}`` from ``q{i}``, ``v{i}``."""
        n = self.n
        kv, kc = n * n, 2 * n * n
        for o in range(n):
            lin = " + ".join(f"{self.k(o * n + i)} * q{i}" for i in range(n))
            vel = " + ".join(f"{self.k(kv + o * n + i)} * v{i}" for i in range(n))
            self.add(f"g{o} = {self.s('G0', o)} + gh * ({lin}) + ghu * ({vel})")
        for r in range(n):
            for t in range(r, n):
                self.add(f"p{r}_{t} = q{r} * q{t}")
        terms: list[list[str]] = [[] for _ in range(n)]
        for m, (r, t, u) in enumerate(itertools.combinations_with_replacement(range(n), 3)):
            self.add(f"m{m} = p{r}_{t} * q{u}")
            for o in range(n):
                terms[o].append(f"{self.k(kc + m * n + o)} * m{m}")
        for o in range(n):
            self.add(
                f"c{o} = " + " + ".join(terms[o]),
                f"a{o} = g{o} - {self.s('CL', o)} * v{o} - {self.s('KL', o)} * q{o} - s2 * c{o}",
            )

    def compile(
        self, name: str, args: str, head: tuple[str, ...] = (), tail: tuple[str, ...] = ()
    ) -> Callable:
        """The function ``name(args)``: the loop over samples of :attr:`lines`, inlined in
        the caller; with :meth:`variant`, one compiled function per variant (not inlined:
        the caller runs one of them per call, and inlined, the copies' code slowed the
        loop at a few lanes), called where its condition holds."""
        hoist = [f"    k{j} = K[{j}]" for j in sorted(self.consts)]
        ns: dict = {}
        if self.variants:
            body = []
            for i, (cond, lines) in enumerate(self.variants):
                loop = "\n".join([f"def v{i}(S, Fl, K, W):", *hoist, "    for b in range(W):",
                                  *lines])  # fmt: skip
                exec(compile(loop + "\n", f"<uq_deltawing.struct_kernel.{name}_{i}>", "exec"), ns)  # noqa: S102
                ns[f"{name}_{i}"] = numba.njit(fastmath=_FM, error_model="numpy", _nrt=False)(
                    ns.pop(f"v{i}")
                )
                body += [
                    f"    {'if' if i == 0 else 'elif'} {cond}:",
                    f"        {name}_{i}(S, Fl, K, W)",
                ]
        else:
            body = [*hoist, "    for b in range(W):", *self.lines]
        src = "\n".join([f"def {name}({args}):", *head, *body, *tail])
        exec(compile(src + "\n", f"<uq_deltawing.struct_kernel.{name}>", "exec"), ns)  # noqa: S102
        return ns[name]


def deriv(S, K, W, dims):  # noqa: ANN001
    """``fk = f(zs)`` and the modal forces ``force`` for the samples 0..W-1 (RK4)."""
    raise NotImplementedError  # compiled only: the overload below


def predict(S, Fl, K, W, dims, rot):  # noqa: ANN001
    """Predictor ``pz``, the modifier (not at a sample's first Hamming step: ``first``),
    ``base`` (the corrector's known part), the forces at the modified value
    (``force_old``) and the first corrector value ``zc``, for the samples 0..W-1; the
    history in the slots of rotation ``rot`` (:data:`HISTORY`)."""
    raise NotImplementedError


def correct(S, Fl, K, tol, W, dims):  # noqa: ANN001
    """One corrector pass for the samples not ``done``: counts it in ``NP``, updates
    ``zc`` and ``force_old``, marks the converged ones done; returns how many are not."""
    raise NotImplementedError


def finish(S, Fl, K, W, dims, rot, every):  # noqa: ANN001
    """Final value (Hamming samples, ``ham``; ``zn`` holds the RK4 value of the others),
    its derivative and the new history, in the slots of rotation ``rot``
    (:data:`HISTORY`). ``every`` (each sample takes this substep or never steps again):
    the value and derivative go to the slots of ``Z3`` and ``F3`` and the caller renames
    (``rot = (rot + 3) % 4``); else (at rotation 0 only: :func:`unrotate` first), for the
    active samples (``act``), the state and derivative histories shift by masked copies
    (``F3`` is never read by the scheme, so it is not kept) and the new value and
    derivative go to ``Z0``, ``F0``. Not to ``zn``, ``fk`` either way."""
    raise NotImplementedError


@overload(deriv, inline="always")
def _ol_deriv(S, K, W, dims):  # noqa: ANN001
    g = _Gen(len(dims))
    g.sample()
    g.load("zs")
    g.deriv()
    g.add(*(f"{g.s('force', o)} = g{o}" for o in range(g.n)))
    g.add(*(f"{g.s('fk', i)} = {g.f(i)}" for i in range(2 * g.n)))
    return g.compile("deriv_impl", "S, K, W, dims")


@overload(predict, inline="always")
def _ol_predict(S, Fl, K, W, dims, rot):  # noqa: ANN001
    g = _Gen(len(dims))
    n = g.n
    for g.rot in range(4):
        g.sample()
        g.add(f"hs = {g.s('HS')}", f"fb = {g.fl('first')}")
        for i in range(2 * n):
            g.add(
                f"pv = {g.s('Z3', i)} + {PREDICTOR!r} * hs * "
                f"(2.0 * {g.s('F0', i)} - {g.s('F1', i)} + 2.0 * {g.s('F2', i)})",
                f"{g.s('pz', i)} = pv",
                f"pp = {g.s('PP', i)}",
                f"cp = {g.s('CP', i)}",
                f"{g.z(i)} = pv if fb else pv - {MODIFIER!r} * (pp - cp)",
                f"bs{i} = 0.125 * (9.0 * {g.s('Z0', i)} - {g.s('Z2', i)} + 3.0 * hs * "
                f"(2.0 * {g.s('F0', i)} - {g.s('F1', i)}))",
                f"{g.s('base', i)} = bs{i}",
            )
        g.deriv()
        g.add(*(f"{g.s('force_old', o)} = g{o}" for o in range(n)))
        g.add(*(f"{g.s('zc', i)} = bs{i} + {CORRECTOR!r} * hs * {g.f(i)}" for i in range(2 * n)))
        g.variant(f"rot == {g.rot}" if g.rot < 3 else "True")
    return g.compile("predict_impl", "S, Fl, K, W, dims, rot")


@overload(correct, inline="always")
def _ol_correct(S, Fl, K, tol, W, dims):  # noqa: ANN001
    g = _Gen(len(dims))
    n = g.n
    g.sample()
    g.add(f"hs = {g.s('HS')}", f"dn = {g.fl('done')}", f"{g.s('NP')} += 0.0 if dn else 1.0")
    g.load("zc")
    g.deriv()
    g.add("ch = 0.0", f"sz = {g.s('FS')}")
    for o in range(n):
        g.add(
            f"fo = {g.s('force_old', o)}",
            f"ch = max(ch, abs(g{o} - fo))",
            f"sz = max(sz, abs(g{o}))",
            f"{g.s('force_old', o)} = fo if dn else g{o}",
        )
    for i in range(2 * n):
        g.add(
            f"{g.s('zc', i)} = {g.z(i)} if dn else {g.s('base', i)} + {CORRECTOR!r} * hs * {g.f(i)}"
        )
    g.add("dn = dn or not ch > tol * sz", f"{g.fl('done')} = dn", "n_open += 0 if dn else 1")
    return g.compile(
        "correct_impl", "S, Fl, K, tol, W, dims", head=("    n_open = 0",),
        tail=("    return n_open",),
    )  # fmt: skip


@overload(finish, inline="always")
def _ol_finish(S, Fl, K, W, dims, rot, every):  # noqa: ANN001
    g = _Gen(len(dims))
    n = g.n
    for ev in (True, False):
        for g.rot in range(4):  # one copy per rotation: the code grows, a step runs one
            g.sample()
            g.add(f"hb = {g.fl('ham')}")
            if not ev:
                g.add(f"ab = {g.fl('act')}")
            for i in range(2 * n):  # every load unconditional (else not vectorized)
                g.add(
                    f"c = {g.s('zc', i)}",
                    f"p = {g.s('pz', i)}",
                    f"r = {g.s('zn', i)}",
                    f"pp = {g.s('PP', i)}",
                    f"cp = {g.s('CP', i)}",
                    f"{g.z(i)} = c + {FINAL!r} * (p - c) if hb else r",
                    f"{g.s('PP', i)} = p if hb else pp",
                    f"{g.s('CP', i)} = c if hb else cp",
                )
            g.deriv()
            # the shift in the same loop, from the registers: the new value and its
            # derivative go to Z0 and F0 only (zn and fk are not read after the pass; as
            # a second loop the 4n stores and reloads through zn, fk cost a third of it)
            for i in range(2 * n):
                if ev:  # into the free slots, which become Z0, F0 (the loop's rot)
                    g.add(f"{g.s('Z3', i)} = {g.z(i)}", f"{g.s('F3', i)} = {g.f(i)}")
                    continue
                g.add(
                    f"z0 = {g.s('Z0', i)}",
                    f"z1 = {g.s('Z1', i)}",
                    f"z2 = {g.s('Z2', i)}",
                    f"z3 = {g.s('Z3', i)}",
                    f"{g.s('Z3', i)} = z2 if ab else z3",
                    f"{g.s('Z2', i)} = z1 if ab else z2",
                    f"{g.s('Z1', i)} = z0 if ab else z1",
                    f"{g.s('Z0', i)} = {g.z(i)} if ab else z0",
                    f"f0 = {g.s('F0', i)}",
                    f"f1 = {g.s('F1', i)}",
                    f"f2 = {g.s('F2', i)}",
                    f"{g.s('F2', i)} = f1 if ab else f2",
                    f"{g.s('F1', i)} = f0 if ab else f1",
                    f"{g.s('F0', i)} = {g.f(i)} if ab else f0",
                )
            g.variant(f"every and rot == {g.rot}" if ev else "True")
            if not ev:  # the masked shift only at rotation 0 (the caller's unrotate)
                break
    return g.compile("finish_impl", "S, Fl, K, W, dims, rot, every")
