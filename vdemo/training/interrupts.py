"""Let a Ctrl-C or a preemption's ``SystemExit`` leave training as what it is.

tensordict 0.15's ``TensorDict.__exit__`` returns a TensorDict when the block is left by an
exception that is not an ``Exception`` (``KeyboardInterrupt``, ``SystemExit``), and Python
then asks whether that value is true, which tensordict refuses with a ``RuntimeError``. So a
signal that lands inside one of TorchRL's ``with params.to_module(...)`` blocks (the PPO
loss's) became "Converting a tensordict to boolean value is not permitted": a Ctrl-C showed
that error, and a submitit requeue (a ``SystemExit`` from its signal handler) ended the job
as failed instead of requeuing it. No release of tensordict fixes it yet; this undoes it.
"""

from __future__ import annotations

from contextlib import contextmanager


@contextmanager
def interrupts_propagate():
    """Re-raise the interrupt that a tensordict ``with`` block turned into a ``RuntimeError``."""
    try:
        yield
    except RuntimeError as err:
        cause = err.__context__
        if isinstance(cause, BaseException) and not isinstance(cause, Exception) and "tensordict" in str(err):
            raise cause from None
        raise
