"""The one error type that user input raises: it names the field and the problem."""


class InputError(ValueError):
    """Bad user input (scenario, file, option): rendered as one line ``field: problem``."""

    def __init__(self, field: str, problem: str) -> None:
        self.field = field
        self.problem = problem
        super().__init__(f"{field}: {problem}")


class PlanInfeasible(RuntimeError):
    """No route at all: the plan's status is ``infeasible``, with ``reason`` (one line)."""

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(reason)
