"""The package's one JSON serializer: strict JSON everywhere."""

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from biped_hill.jsonio import dumps, to_jsonable


def _strict(text):
    def refuse(name):
        raise AssertionError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def test_non_finite_numbers_become_null_and_numpy_becomes_plain():
    @dataclass(frozen=True)
    class P:
        a: float
        b: tuple

    value = {
        "nan": float("nan"),
        "inf": np.float64(np.inf),
        "arr": np.array([[1.0, np.nan], [-np.inf, 2.5]]),
        "int": np.int64(3),
        "bool": np.bool_(True),
        "dc": P(math.nan, (1, np.float32(0.5))),
        "path": Path("/tmp/x"),
    }
    out = _strict(dumps(value))
    assert out == {
        "nan": None,
        "inf": None,
        "arr": [[1.0, None], [None, 2.5]],
        "int": 3,
        "bool": True,
        "dc": {"a": None, "b": [1, 0.5]},
        "path": "/tmp/x",
    }
    assert type(to_jsonable(np.int64(3))) is int and type(to_jsonable(np.bool_(False))) is bool


def test_unknown_types_are_refused():
    with pytest.raises(TypeError, match="object"):
        dumps({"x": object()})
