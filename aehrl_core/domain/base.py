"""The strict, frozen pydantic base every aehrl data model derives from."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, StringConstraints


class StrictModel(BaseModel):
    """Unknown keys are errors, values are not coerced across types, NaN/inf are refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False)


def _list_to_tuple(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


#: An ``[x, y]`` pair as YAML/JSON writes it, validated strictly as two floats.
Pair = Annotated[tuple[float, float], BeforeValidator(_list_to_tuple)]
#: An entity id: non-empty, no whitespace.
Id = Annotated[str, StringConstraints(min_length=1, max_length=64, pattern=r"^[^\s]+$")]
