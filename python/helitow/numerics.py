"""Numerical methods shared by the trims: one damped Newton–Raphson.

Floor: above the errors, below every algorithm that solves equations (the tow trim, the
helicopter trim).
"""

from __future__ import annotations

import _signal  # type: ignore[import-not-found]  # the C module: no enum round trip (~20 us)
import signal
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from typing import Any, TypeVar

import numpy as np

from .errors import TrimError

__all__ = ["newton"]

T = TypeVar("T")
Residual = Callable[[np.ndarray], tuple[np.ndarray, Any]]


def newton(fun: Residual, z0: np.ndarray, names: list[str], *, tol: float, max_iter: int,
           fd_step: Callable[[np.ndarray, int], float], what: str = "Newton-Raphson",
           jacobian_every: int = 1, scale: np.ndarray | None = None,
           max_scaled_step: float = np.inf) -> tuple[np.ndarray, np.ndarray, Any, list[float]]:
    """Solve ``fun(z)[0] = 0`` from ``z0``.

    Forward-difference Jacobian (column j with the step ``fd_step(z, j)``), rebuilt every
    ``jacobian_every`` iterations and updated by Broyden's rank-one formula in between; the
    Newton step limited to ``max_scaled_step`` in units of ``scale``; backtracking until
    the residual norm decreases (Armijo, factor 1e-4). ``fun`` returns (residual, aux); the
    aux of the solution is returned with it: (z, residual, aux, history of |R|).

    Raises :class:`TrimError` (named by ``what``, with each equation's residual) when the
    initial residual is not finite, when no descent is found along a step, or after
    ``max_iter`` iterations."""
    z = np.array(z0, dtype=float)
    r, aux = fun(z)
    if not np.all(np.isfinite(r)):
        raise TrimError(f"{what}: the residual is not finite at the initial guess",
                        dict(zip(names, map(float, r))), 0, [])
    hist = [float(np.linalg.norm(r))]
    jac: np.ndarray | None = None
    for it in range(1, max_iter + 1):
        if hist[-1] < tol:
            return z, r, aux, hist
        if jac is None or it % jacobian_every == 0:
            jac = np.empty((r.size, z.size))
            for j in range(z.size):
                hj = fd_step(z, j)
                zj = z.copy()
                zj[j] += hj
                jac[:, j] = (fun(zj)[0] - r) / hj
        try:
            dz = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            dz = np.linalg.lstsq(jac, -r, rcond=None)[0]
        if scale is not None:
            big = np.max(np.abs(dz) / scale)
            if big > max_scaled_step:
                dz *= max_scaled_step / big
        lam = 1.0
        while lam > 1e-3:
            step = lam * dz
            rn, auxn = fun(z + step)
            nn = float(np.linalg.norm(rn))
            if np.all(np.isfinite(rn)) and nn < (1 - 1e-4 * lam) * hist[-1]:
                break
            lam *= 0.5
        else:
            raise TrimError(f"{what} stalled after {it} iterations (no descent along the "
                            "Newton step)", dict(zip(names, map(float, r))), it, hist)
        jac = jac + np.outer(rn - r - jac @ step, step) / (step @ step)
        z, r, aux = z + step, rn, auxn
        hist.append(nn)
    if hist[-1] < tol:
        return z, r, aux, hist
    raise TrimError(f"{what} did not converge in {max_iter} iterations "
                    f"(|R| = {hist[-1]:.3e}, tolerance {tol:.1e})",
                    dict(zip(names, map(float, r))), max_iter, hist)


_POOL: list[ThreadPoolExecutor] = []


def background() -> ThreadPoolExecutor:
    """The one worker thread of the inverse simulation's work flown ahead (IS1's next
    warm-start prediction, IS2's priors), created at first use. The Rust integrations
    release the GIL, so it runs beside the main thread's coupled model and solves.
    Hand it work with :func:`submit` and take results with :func:`wait`."""
    if not _POOL:
        _POOL.append(ThreadPoolExecutor(max_workers=1, thread_name_prefix="helitow-ahead"))
    return _POOL[0]


_SIGINT = int(signal.SIGINT)
_PENDING: list[bool] = []  # a SIGINT that came while interrupts were deferred


def _defer(signum: int, frame: object) -> None:
    _PENDING.append(True)


@contextmanager
def interrupts_deferred() -> Iterator[None]:
    """Ctrl-C held back while the body runs, then raised as :class:`KeyboardInterrupt`.

    A KeyboardInterrupt raised inside ``Future.result`` or ``Executor.submit`` can land
    between a lock's acquire and the ``try`` that releases it: the future's lock then stays
    held by the main thread, the worker blocks for ever in ``set_result`` and the process
    hangs at exit joining it (or a later ``with`` releases a lock it does not hold). Only
    the main thread runs Python's signal handlers; elsewhere, or when SIGINT is not
    Python's default handler (the user's own, or ignored), nothing changes."""
    if (threading.current_thread() is not threading.main_thread()
            or _signal.getsignal(_SIGINT) is not signal.default_int_handler):
        yield
        return
    _signal.signal(_SIGINT, _defer)
    try:
        yield
    finally:
        _signal.signal(_SIGINT, signal.default_int_handler)
    if _PENDING:
        _PENDING.clear()
        raise KeyboardInterrupt


def submit(fn: Callable[..., T], /, *args: Any) -> Future[T]:
    """``fn(*args)`` in the :func:`background` worker, Ctrl-C held back while it is
    queued (:func:`interrupts_deferred`)."""
    with interrupts_deferred():
        return background().submit(fn, *args)


def wait(future: Future[T]) -> T:
    """The worker's result (its exception re-raised), Ctrl-C held back until it has come
    (:func:`interrupts_deferred`): the main thread never leaves the future's lock held."""
    with interrupts_deferred():
        return future.result()
