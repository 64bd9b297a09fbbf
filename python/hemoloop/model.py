"""hemoloop.Model: a model file and the changes made to it (set, scale, scenarios).

A Model is the file it was loaded from plus an ordered list of operations, exactly as the CLI's
``--set``, ``--scale`` and ``--scenario`` are: paths by id with ``*`` and ``[key=value]``
selectors, units parsed, ``heart/heart_rate_bpm`` as a parameter (README "Changing the body").
Every operation is checked when it is added (unknown path with did-you-mean, wildcard matching
nothing, unit of the wrong dimension: ModelError); whether the changed model is valid as a whole
is what :meth:`Model.validate` and :func:`hemoloop.run` judge, as the CLI does before a run.
"""

import copy
import json
import os

from hemoloop import _core
from hemoloop.errors import ModelError  # noqa: F401


def _text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


class Model:
    """A model file with overrides. Build one with :meth:`load` or :meth:`builtin`."""

    def __init__(self, path, _ops=None, _scenarios=None):
        self.path = os.path.abspath(os.fspath(path))
        self._ops = list(_ops or [])
        self._scenarios = list(_scenarios or [])
        self._refresh()

    # --- construction -------------------------------------------------------------------------
    @classmethod
    def load(cls, path):
        """The model file at ``path`` (JSON, or openBF YAML); ModelError if it is invalid."""
        return cls(path)

    @classmethod
    def builtin(cls):
        """The model ``hemoloop run`` uses when none is given (models/whole_body.json)."""
        return cls(_core.default_model_path())

    def copy(self):
        """An independent copy (its changes do not affect this one)."""
        return Model(self.path, copy.deepcopy(self._ops), copy.deepcopy(self._scenarios))

    # --- changes ------------------------------------------------------------------------------
    def set(self, path, value, unit=None):
        """Sets every value ``path`` names to ``value`` (in ``unit``: "cm", "mmHg", "ml/s", "bpm"
        ...; None = the file's units). Returns self, so that calls chain."""
        if unit is not None and not isinstance(value, (int, float)):
            raise ModelError(f"set({path!r}, {value!r}, unit={unit!r}): a unit goes with a number value")
        if unit:
            _core.parse_override("set", f"{path}=1{unit}", "python")  # the unit's syntax, as the CLI checks it
        text = f"--set {path}={_text(value)}{unit or ''}"  # as the CLI writes it: the same messages
        op = {"kind": "set", "path": path, "value": value, "unit": unit or "", "origin": "python", "text": text}
        return self._add([op])

    def scale(self, path, factor):
        """Multiplies every value ``path`` names by ``factor``. Returns self."""
        if isinstance(factor, bool) or not isinstance(factor, (int, float)):
            raise ModelError(f"scale({path!r}, {factor!r}): the factor must be a number")
        op = {"kind": "scale", "path": path, "value": float(factor), "unit": "", "origin": "python",
              "text": f"--scale {path}={_text(factor)}"}
        return self._add([op])

    def add(self, array, element):
        """Appends ``element`` (a dict as the model file writes it, with a text "id"; a probe with
        its "name") to ``array``, as a scenario's ``"add"`` does: "stenoses", "solutes",
        "metabolism" or "probes" (README "Changing the body"). A
        number may be a text with its unit ("1 cm"); whether the element is valid (its vessel,
        position, area_reduction, id) is judged by :meth:`validate` and :func:`hemoloop.run`, as
        for the file's own elements. Returns self."""
        op = json.loads(_core.add_operation(array, json.dumps(element), "python"))
        return self._add([op])

    def apply(self, scenario):
        """Applies a scenario file (models/scenarios/*.json: description, source, add,
        operations), as ``--scenario`` does. Returns self."""
        sc = json.loads(_core.read_scenario(os.fspath(scenario)))
        sc["file"] = os.path.abspath(sc["file"])
        self._add(sc.pop("operations"))
        self._scenarios.append(sc)
        return self

    def _add(self, ops):
        before = self._ops
        self._ops = before + ops
        try:
            self._refresh()
        except Exception:
            self._ops = before  # a refused change leaves the model as it was
            raise
        return self

    def _refresh(self):
        doc, applied = _core.apply_overrides(self.path, json.dumps(self._ops))
        self._doc = doc
        self._applied = json.loads(applied)

    # --- reading ------------------------------------------------------------------------------
    def get(self, path):
        """The value ``path`` names, in the file's units (after the changes); a path with ``*`` or
        a selector gives a dict {path by id: value}."""
        return json.loads(_core.values_at(self._doc, self.path, path))

    def to_json(self, indent=None):
        """The changed model as model-file JSON text (``json.loads`` makes it a dict)."""
        return json.dumps(json.loads(self._doc), indent=indent) if indent else self._doc

    @property
    def overrides(self):
        """Every value changed so far, as summary.json lists them."""
        return copy.deepcopy(self._applied)

    @property
    def scenarios(self):
        """The scenario files applied (file, description, source)."""
        return copy.deepcopy(self._scenarios)

    def validate(self, strict=False):
        """Every check a run makes before it starts (``hemoloop validate``): returns the CLI's
        lines (warnings, then "...: valid: ..."); raises ModelError with the CLI's message if the
        model is invalid (``strict``: a plausibility warning makes it so)."""
        valid, lines = _core.validate(self.path, json.dumps(self._ops), strict)
        if not valid:
            message = "\n".join(lines)
            raise ModelError(message[len("error: "):] if message.startswith("error: ") else message)
        return lines

    def __repr__(self):
        return f"Model({self.path!r}, {len(self._ops)} operation{'s' if len(self._ops) != 1 else ''})"
