"""How a run ended, and the codes of the per-step QP mode column."""

from __future__ import annotations

from enum import StrEnum

from controllers.mpc import StepMode


class RunStatus(StrEnum):
    """Outcome of one run, as written to summary.json."""

    PENDING = "pending"
    COMPLETED = "completed"
    DIVERGED = "diverged"
    FAILED = "failed"
    INTERRUPTED = "interrupted"


#: Codes of the ``qp_mode_<loop>`` CSV columns.
QP_MODE_CODE = {StepMode.SOLVED_UNCONSTRAINED: 0, StepMode.SOLVED_QP: 1, StepMode.FALLBACK: 2}
