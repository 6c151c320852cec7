"""Strict number types and the base model of every scenario section."""

from typing import Annotated, TypeVar

from pydantic import BaseModel, ConfigDict, Field

# Numbers and booleans are strict: "700" or "yes" is an error, not coerced (an int is still
# accepted where a float is expected; a float such as 50.0 is not accepted for a count).
Finite = Annotated[float, Field(strict=True, allow_inf_nan=False)]
Positive = Annotated[float, Field(strict=True, gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(strict=True, ge=0, allow_inf_nan=False)]
Seed = Annotated[int, Field(strict=True, ge=0, le=2**63 - 1)]
Fraction = Annotated[float, Field(strict=True, ge=0, le=1, allow_inf_nan=False)]
Point2 = tuple[Finite, Finite]
ModelT = TypeVar("ModelT", bound=BaseModel)
Vertices = Annotated[list[Point2], Field(max_length=100_000)]


class Strict(BaseModel):
    """Base for every section: unknown fields are errors, floats must be finite."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)
