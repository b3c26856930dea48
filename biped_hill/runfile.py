"""A gait's complete inputs as one JSON file, and the files of the package's optima read as such.

:class:`GaitInputs` holds everything :func:`~biped_hill.gait.run_gait` needs to reproduce a
gait: the gait (theta_knee, template, anchor, clearance, leg_reference), the geometry, the Hill
parameters, the arrangement and sharing rule, the feasibility rules and the sampling.
:meth:`GaitInputs.to_dict` writes it (SI: angles in radians, as computed with, and every float
written as the shortest decimal that reads back as the same float, so a gait re-run from the file
is the same gait bit for bit; an angle made in radians has no decimal in degrees that converts
back exactly); :func:`read_inputs` reads such a file (``biped-hill compare`` writes one per
optimum, within its record: :func:`read_params` also gives the record) and the optimum files
written before it: ``optimize --json`` and reproduce's ``optimum.json``, whose missing fields (the
rules and sampling, and for ``optimize --json`` the plan's anchor and template where not searched)
are taken from ``base``, the command line's.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from .errors import ParameterError
from .jsonio import to_jsonable
from .params import FeasibilityRules, GaitParams, Geometry, HillParams, Sampling, TemplateParams

KIND = "biped_hill.gait_inputs"  # the "kind" of a file of GaitInputs


@dataclass(frozen=True, kw_only=True)
class GaitInputs:
    """Every input of one scored gait (the keyword arguments of :func:`~biped_hill.gait.run_gait`).

    Attributes
    ----------
    gait : GaitParams;  geometry : Geometry;  hill : HillParams;  sampling : Sampling
    rules : FeasibilityRules
    arrangement : str
        A name of :data:`~biped_hill.actuation.ARRANGEMENTS`.
    sharing : str or None
        A sharing rule's name (None: the arrangement's own).
    """

    gait: GaitParams = field(default_factory=GaitParams)
    geometry: Geometry = field(default_factory=Geometry)
    hill: HillParams = field(default_factory=HillParams)
    sampling: Sampling = field(default_factory=Sampling)
    rules: FeasibilityRules = field(default_factory=FeasibilityRules)
    arrangement: str = "single"
    sharing: str | None = None

    def __post_init__(self):
        for name, cls in (
            ("gait", GaitParams),
            ("geometry", Geometry),
            ("hill", HillParams),
            ("sampling", Sampling),
            ("rules", FeasibilityRules),
        ):
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(name, getattr(self, name), f"must be a {cls.__name__}")
        if not isinstance(self.arrangement, str):
            raise ParameterError("arrangement", self.arrangement, "must be an arrangement's name")

    def run_kwargs(self) -> dict:
        """The keyword arguments of :func:`~biped_hill.gait.run_gait` (without ``robot``)."""
        return dict(
            gait=self.gait,
            geometry=self.geometry,
            hill=self.hill,
            sampling=self.sampling,
            rules=self.rules,
            arrangement=self.arrangement,
            sharing=self.sharing,
        )

    def to_dict(self) -> dict:
        """The JSON object of the file (``kind`` :data:`KIND`; SI units, angles in radians)."""
        gait = {f.name: getattr(self.gait, f.name) for f in dataclasses.fields(self.gait)}
        gait["template"] = dataclasses.asdict(self.gait.template)
        return to_jsonable(
            {
                "kind": KIND,
                "gait": gait,
                "units": "SI (angles in rad)",
                "geometry": dataclasses.asdict(self.geometry),
                "hill": {f.name: getattr(self.hill, f.name) for f in dataclasses.fields(self.hill)},
                "arrangement": self.arrangement,
                "sharing": self.sharing,
                "rules": {f.name: getattr(self.rules, f.name) for f in dataclasses.fields(self.rules)},
                "sampling": {f.name: getattr(self.sampling, f.name) for f in dataclasses.fields(self.sampling)},
            }
        )

    @classmethod
    def from_dict(cls, obj: dict) -> GaitInputs:
        """The inputs of a :meth:`to_dict` object (ParameterError naming what is wrong)."""
        try:
            g = obj["gait"]
            template = TemplateParams(**g["template"])
            gait = GaitParams(**{**g, "template": template})  # every field written (torso: held if absent)
            hill = {k: tuple(v) if isinstance(v, list) else v for k, v in obj["hill"].items()}
            return cls(
                gait=gait,
                geometry=Geometry(**obj["geometry"]),
                hill=HillParams(**hill),
                sampling=Sampling(**obj["sampling"]),
                rules=FeasibilityRules(**obj["rules"]),
                arrangement=obj["arrangement"],
                sharing=obj["sharing"],
            )
        except (KeyError, TypeError) as exc:
            raise ParameterError("params", _short(obj), f"is not a complete gait-inputs object ({exc!r})") from None


def _short(obj) -> str:
    return str(obj.get("kind", "a JSON object")) if isinstance(obj, dict) else type(obj).__name__


def _per_muscle(value):
    """A per-muscle list that is one shared value as that value, else a tuple."""
    if isinstance(value, list):
        return value[0] if len(set(value)) == 1 else tuple(value)
    return value


def _from_optimize(obj: dict, base: GaitInputs) -> GaitInputs:
    """``optimize --json``: its Hill parameters (with the slack lengths it used), gait and geometry;
    the template's fields it searched; the rest from ``base``."""
    tpl = base.gait.template
    searched = {k: obj[k] for k in ("xd0", "zd0", "r0") if k in obj}
    if "theta0_deg" in obj:
        searched["theta0"] = math.radians(obj["theta0_deg"])
    gait = dataclasses.replace(
        base.gait, theta_knee=math.radians(obj["theta_knee_deg"]), template=dataclasses.replace(tpl, **searched)
    )
    geometry = Geometry(obj["l_ex"], math.radians(obj["theta_ex_knee_deg"]), math.radians(obj["theta_ex_hip_deg"]))
    hill = dataclasses.replace(
        base.hill,
        k1=_per_muscle(obj["k1"]),
        k2=_per_muscle(obj["k2"]),
        c1=_per_muscle(obj["c1"]),
        x_a0=_per_muscle(obj["x_a0"]),
        x_b0=tuple(obj["x_b0"]) if obj.get("x_b0") is not None and any(obj.get("slack_offset", [])) else base.hill.x_b0,
    )
    return dataclasses.replace(
        base,
        gait=gait,
        geometry=geometry,
        hill=hill,
        arrangement=obj.get("arrangement", base.arrangement),
        sharing=obj.get("sharing", base.sharing),
    )


def _from_reproduce(obj: dict, base: GaitInputs) -> GaitInputs:
    """reproduce's (and sweep's) ``optimum.json``: the sweep's optimum, the rest from ``base``; the
    body (leg_reference, torso), slack rule and tendon strain, which the optimum records only when
    they are not the defaults, are the defaults when absent (not ``base``'s)."""
    o = obj["optimum"]
    paper = GaitParams()  # the body's defaults
    gait = dataclasses.replace(
        base.gait,
        theta_knee=math.radians(o["theta_knee"]),
        template=TemplateParams(**o["template"]),
        anchor=o["anchor"],
        clearance=o["clearance"],
        leg_reference=o.get("leg_reference", paper.leg_reference),  # absent: the paper's body
        torso=o.get("torso", paper.torso),
    )
    geometry = Geometry(o["l_ex"], math.radians(o["theta_ex_knee"]), math.radians(o["theta_ex_hip"]))
    defaults = HillParams()  # the sweep records its slack rule only when it is not the default
    hill = dataclasses.replace(
        base.hill,
        k1=o["k1"],
        k2=o["k2"],
        c1=o["c1"],
        x_a0=o["x_a0"],
        convention=o["hill_convention"],
        slack=o.get("slack", defaults.slack),
        tendon_strain=o.get("tendon_strain", defaults.tendon_strain),
    )
    return dataclasses.replace(
        base, gait=gait, geometry=geometry, hill=hill, arrangement=o["arrangement"], sharing=o["sharing"]
    )


def is_compare_record(obj) -> bool:
    """Whether a file's JSON object is a record of ``biped-hill compare`` (``optima/*.json``: one
    (speed, actuation), its ``actuation`` and its optimum's ``inputs``, null when none was planned)."""
    return isinstance(obj, dict) and isinstance(obj.get("actuation"), str) and "inputs" in obj


def _no_optimum(obj: dict) -> str:
    """Why a compare record without inputs cannot be run."""
    speed = obj.get("speed")
    at = f" at {speed:g} m/s" if isinstance(speed, int | float) and not isinstance(speed, bool) else ""
    return (
        f"is a compare record that found no optimum for {obj['actuation']}{at} (its search planned no gait: "
        "inputs null), so there is nothing to run"
    )


def inputs_from(obj: dict, base: GaitInputs | None = None) -> GaitInputs:
    """The GaitInputs of a file's JSON object: a gait-inputs file, a compare optimum (its
    ``inputs``), ``optimize --json``, or reproduce's ``optimum.json`` (missing fields from ``base``)."""
    base = base or GaitInputs()
    if not isinstance(obj, dict):
        raise ParameterError("params", _short(obj), "must be a JSON object")
    if is_compare_record(obj) and obj["inputs"] is None:
        raise ParameterError("params", "a compare record", _no_optimum(obj))
    try:
        if obj.get("kind") == KIND:
            return GaitInputs.from_dict(obj)
        if isinstance(obj.get("inputs"), dict) and obj["inputs"].get("kind") == KIND:
            return GaitInputs.from_dict(obj["inputs"])
        if isinstance(obj.get("optimum"), dict):
            return _from_reproduce(obj, base)
        if "theta_knee_deg" in obj and "k1" in obj and "l_ex" in obj:
            return _from_optimize(obj, base)
    except KeyError as exc:
        raise ParameterError("params", _short(obj), f"lacks the field {exc}") from None
    raise ParameterError(
        "params", _short(obj), "is not a gait-inputs file, a compare optimum, optimize --json or an optimum.json"
    )


def read_inputs(path, base: GaitInputs | None = None) -> GaitInputs:
    """The GaitInputs of the JSON file at ``path`` (see :func:`inputs_from`)."""
    return read_params(path, base)[0]


def read_params(path, base: GaitInputs | None = None) -> tuple[GaitInputs, object]:
    """The GaitInputs of the JSON file at ``path`` (see :func:`inputs_from`) and the file's JSON
    object, for what a file records beside the inputs (a compare record's actuation:
    :func:`is_compare_record`). A file that is none of the files read is refused naming its path."""
    p = Path(path)
    try:
        obj = json.loads(p.read_text())
    except OSError as exc:
        raise ParameterError("params", str(p), f"cannot be read ({exc.strerror or exc})") from None
    except json.JSONDecodeError as exc:
        raise ParameterError("params", str(p), f"is not JSON ({exc.msg} at line {exc.lineno})") from None
    try:
        return inputs_from(obj, base), obj
    except ParameterError as exc:
        if exc.name != "params":  # a field's value (a Hill parameter, a rule): its own name
            raise
        raise ParameterError("params", str(p), exc.requirement) from None


def write_inputs(inputs: GaitInputs, path) -> Path:
    """Write ``inputs`` as a gait-inputs JSON file (atomically); the path."""
    from .files import atomic_write

    text = json.dumps(inputs.to_dict(), indent=1, allow_nan=False) + "\n"
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))
    return Path(path)
