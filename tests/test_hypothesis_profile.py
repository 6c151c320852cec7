"""The shared hypothesis profile: every property test is derandomised, without a deadline."""

from hypothesis import given, settings
from hypothesis import strategies as st

DRAWN: list[list[int]] = []


@settings(max_examples=5)  # a test's own settings keep the profile's
@given(st.integers())
def _draw(x: int) -> None:
    DRAWN[-1].append(x)


def test_the_profile_is_loaded_and_derandomised():
    assert settings.default.derandomize and settings.default.deadline is None
    for _ in range(2):
        DRAWN.append([])
        _draw()
    assert DRAWN[0] == DRAWN[1]  # the same examples on every run
