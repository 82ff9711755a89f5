"""Parameters by their contract names, for every driver of our FMUs: read
from parameters.json or a dict, checked against the FMU's variables (an
unknown name is refused with the closest known ones), and overridden for a
few runs only with `overridden`, which restores the previous values even
after an exception."""

from __future__ import annotations

import difflib
import json
import math
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator, Mapping

from deasim.runtime.fmu import Variable

ParamSource = Mapping[str, Any] | str | Path | None


def load_parameters(source: ParamSource) -> dict[str, Any]:
    """Parameters from a dict, or a JSON file in the form of parameters.json
    (a "values" object) or a flat object of name: value."""
    if source is None:
        return {}
    if isinstance(source, (str, Path)):
        path = Path(source)
        try:
            doc = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"cannot read parameters from {path}: {exc}") from exc
        source = doc.get("values", doc) if isinstance(doc, dict) else doc
        if not isinstance(source, dict):
            raise ValueError(f"{path}: expected a JSON object (with a 'values' object)")
    return dict(source)


class ParameterSet:
    """The parameters a driver sets before each run: `variables` (the FMU's,
    by name) and `params` (the values set, by name) are the driver's."""

    variables: dict[str, Variable]
    params: dict[str, Any]

    def parameter_names(self) -> list[str]:
        return [n for n, v in self.variables.items() if v.causality == "parameter"]

    def set_params(self, values: Mapping[str, Any]) -> None:
        """Sets parameters by their contract names; unknown names are refused
        with the closest known ones."""
        for name, value in values.items():
            var = self.variables.get(name)
            if var is None or var.causality != "parameter":
                close = difflib.get_close_matches(name, self.parameter_names(), n=3)
                hint = f" (did you mean {', '.join(close)}?)" if close else ""
                raise ValueError(f"unknown parameter {name!r}{hint}")
            self.params[name] = _coerce(var, value)

    @contextmanager
    def overridden(self, values: Mapping[str, Any]) -> Iterator["ParameterSet"]:
        """Parameters changed for the runs inside the `with` block only; the
        previous values come back afterwards, also after an exception:

        >>> with act.overridden({"frame.enabled": False}):
        ...     film_only = act.run(motion)
        """
        saved = dict(self.params)
        try:
            self.set_params(values)
            yield self
        finally:
            self.params = saved

    def parameter_value(self, name: str) -> Any:
        """The value a run uses: the one set, or the FMU's default."""
        if name in self.params:
            return self.params[name]
        var = self.variables[name]
        return _coerce(var, var.start)


def _coerce(var: Variable, value: Any) -> Any:
    """A parameter value of the variable's type, or a readable ValueError."""
    try:
        if var.type == "Boolean":
            if isinstance(value, str):
                low = value.strip().lower()
                if low not in ("true", "false", "1", "0"):
                    raise ValueError
                return low in ("true", "1")
            if value not in (True, False, 0, 1):
                raise ValueError
            return bool(value)
        if var.type == "Integer":
            f = float(value)
            if not f.is_integer():
                raise ValueError
            return int(f)
        f = float(value)
        if math.isnan(f):
            return f  # let the FMU refuse it with its own message
        return f
    except (TypeError, ValueError):
        raise ValueError(f"parameter {var.name} = {value!r} is not a valid {var.type}") from None
