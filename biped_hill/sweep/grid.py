"""What a sweep covers and what it finds: the grid, the optimum, the result.

The grid's axes are those of :data:`biped_hill.space.AXES` (one SweepGrid field each, read from
there). The tables here name the Dataset's default dimensions (:data:`DIMS`: the axes swept by
default; a template axis is a dimension only when given), their units in the files users read
(:data:`UNITS`) and the plan variables recorded per plan point, a theta_knee and a template
point (:data:`RESIDUALS`, :data:`PLAN_VARS`). Angles are radians in :class:`SweepGrid` and
:class:`Optimum` and degrees in the Dataset and the files (:data:`ANGLES`, converted by
:mod:`biped_hill.units`).
"""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import asdict, dataclass, field, fields, make_dataclass, replace

import numpy as np

from .. import space
from ..display import html_table, short_repr
from ..errors import ParameterError
from ..jsonio import OMIT_DEFAULT
from ..limits import check_memory
from ..params import GaitParams, Geometry, HillParams, TemplateParams, check_convention
from ..units import degrees_all, radians_all

# the default dimensions: the axes swept by default, in the declaration's order
GAIT_DIMS = tuple(a.dim for a in space.in_order() if a.swept and a.owner != "hill")
HILL_DIMS = tuple(a.dim for a in space.in_order() if a.swept and a.owner == "hill")
DIMS = GAIT_DIMS + HILL_DIMS
# peak memory of one gait through the sweep: task arrays, the Dataset and the CSV table
BYTES_PER_GAIT = 2048
# every axis's dimension -> its unit in the Dataset and the files (angles in degrees)
UNITS = {a.dim: a.display_unit for a in space.AXES}
# the plan's residuals (MODEL section 5), per theta_knee: name -> (description, unit)
RESIDUALS = {
    "touchdown_hip_error_x": ("flight hip at t_f minus the next step's planned hip, x", "m"),
    "touchdown_hip_error_z": ("flight hip at t_f minus the next step's planned hip, z", "m"),
    "touchdown_toe_error_x": ("swing toe at t_f minus (L, 0), x", "m"),
    "touchdown_toe_error_z": ("swing toe at t_f minus (L, 0), z", "m"),
    "min_swing_toe_height": ("lowest height of leg 2's toe over the step", "m"),
    "min_flight_toe1_height": ("lowest height of leg 1's toe in flight", "m"),
    "min_grf_z": ("lowest vertical ground reaction in stance", "N"),
    "max_friction_ratio": ("max |GRF_x| / GRF_z over stance", "1"),
    "takeoff_grf_z": ("vertical ground reaction at the planned take-off", "N"),
    "touchdown_impulse_x": ("ground impulse of the planned touch-down, x", "N s"),
    "touchdown_impulse_z": ("ground impulse of the planned touch-down, z (negative: pulls)", "N s"),
    "impact_energy_loss": ("kinetic energy lost at the planned touch-down", "J"),
    "max_flight_base_residual": ("largest unbalanced base force in flight", "N"),
}
PLAN_VARS = {
    "COT_joint": ("joint-level absolute-work cost of transport", "1"),
    "COT_PMB": ("template cost of transport", "1"),
}
# recorded per plan point only in a sweep at a running speed (run_sweep's ``speed``)
SPEED_VARS = {"touchdown_xd0": ("touch-down speed xd0 that gives the sweep's running speed", "m/s")}


# the axis fields of SweepGrid, in the declaration's order (that of the Dataset's dimensions)
_SWEPT = space.names()
# the angle fields of SweepGrid and Optimum: rad in Python, deg in the Dataset, files and text
ANGLES = tuple(a.name for a in space.AXES if a.angle)
_RADIANS_HINT = "SweepGrid holds radians; SweepGrid.from_degrees takes degrees"


def _values(name: str, values) -> tuple[float, ...]:
    from ..params import check_real

    if values is None or isinstance(values, str | bytes):
        raise ParameterError(name, values, "must be a number or a sequence of numbers")
    if np.ndim(values) == 0:
        values = (values,)
    out = tuple(check_real(name, v) for v in values)
    if not out:
        raise ParameterError(name, values, "needs at least one value")
    if len(set(out)) != len(out):
        raise ParameterError(name, values, "values must be distinct")
    return out


def _check_size(values: dict) -> None:
    """Refuse a grid too big for memory from its axes' lengths, before any work on their values."""
    sizes = []
    for name in _SWEPT:
        value = values.get(name)
        if value is None and not space.axis(name).swept:
            continue  # an axis not swept (the template's value)
        if value is None or isinstance(value, str | bytes):
            raise ParameterError(name, value, "must be a number or a sequence of numbers")
        try:
            sizes.append(1 if np.ndim(value) == 0 else len(value))
        except TypeError:
            raise ParameterError(name, value, "must be a number or a sequence of numbers") from None
    n = float(np.prod(np.array(sizes, dtype=float)))
    check_memory("grid", "x".join(str(k) for k in sizes), n * BYTES_PER_GAIT, f"a grid of {n:.6g} gaits")


def _check_value(name: str, value) -> None:
    """One value (SI) of axis ``name`` through its parameter class's own check."""
    a = space.axis(name)
    a.owner_class(**{a.field: value})


def _check_angles(name: str, values, hint: bool) -> None:
    """Each angle (rad) of field ``name`` through its parameter class's check; ``hint``: an angle of
    more than a turn is refused with a hint that the grid takes radians."""
    for v in values:
        try:
            _check_value(name, v)
        except ParameterError as exc:
            if not hint or abs(v) <= 2 * math.pi:
                raise
            raise ParameterError(exc.name, v, f"{exc.requirement} ({_RADIANS_HINT})", exc.shown) from None


def _axis_fields(kind):
    """One dataclass field per axis of :data:`biped_hill.space.AXES`: the swept ones first (default
    their grid values), then the others (default None: not swept); ``kind`` is the annotation."""
    ordered = [a for a in space.AXES if a.swept] + [a for a in space.AXES if not a.swept]
    return [(a.name, kind, field(default=a.grid)) for a in ordered]


# SweepGrid's axis fields, generated from the declaration (so that a new axis needs no edit here)
_GridAxes = make_dataclass("_GridAxes", _axis_fields("tuple | None"), frozen=True)


@dataclass(frozen=True)
class SweepGrid(_GridAxes):
    """The values of each swept parameter, SI (angles in rad, L_ex in m).

    One field per axis of :data:`biped_hill.space.AXES`, in SI: ``theta_knee``, ``l_ex``,
    ``theta_ex_knee``, ``theta_ex_hip``, ``k1``, ``k2``, ``c1``, ``x_a0`` (swept by default), then
    the template's ``xd0``, ``zd0``, ``r0``, ``theta0`` (default None: not swept, the sweep's
    template value; given values make a dimension of the Dataset and a column of the CSV, before
    theta_knee, and the sweep plans one template per template point).

    Defaults are the paper's eq. (17) grid (108 gaits) with Table 1 muscles. The paper gives
    its angles in degrees: :meth:`from_degrees` takes them so, and :meth:`to_dict` (the record
    in the files) and :meth:`coords` (the Dataset's coordinates) show them so.
    ``hill_convention`` (not swept) is the Hill sign convention of every gait
    (:class:`~biped_hill.params.HillConvention`; default "physical"); ``arrangement`` and
    ``sharing`` (not swept) the muscle arrangement and force-sharing rule of every gait
    (:mod:`biped_hill.actuation`; default the paper's four muscles, whose sharing is exact);
    ``slack`` and ``tendon_strain`` (not swept) the tendon slack rule of every muscle set
    (:attr:`~biped_hill.params.HillParams.slack`; default "role", the paper's; recorded in the
    files only when not at their defaults, so that the default files stay as they were).
    ``given_degrees`` (set by :meth:`from_degrees`; not compared) maps an angle field to the
    degrees it was given in, which label the Dataset and the files exactly; an angle without
    them is labelled :func:`biped_hill.units.degrees` of its radians. Labels that do not
    convert to the field's radians (left by ``dataclasses.replace``), or that are what
    :func:`~biped_hill.units.degrees` gives anyway, are dropped.
    """

    hill_convention: str = "physical"
    """The Hill sign convention of every gait (not swept)."""
    arrangement: str = "single"
    """The muscle arrangement of every gait (not swept)."""
    sharing: str = "min-tension2"
    """The force-sharing rule of an arrangement with more muscles than joints (``single``: exact)."""
    slack: str = field(default="role", metadata={OMIT_DEFAULT: True})
    """The tendon slack rule of every muscle set (HillParams.slack; recorded only when not ``role``)."""
    tendon_strain: float = field(default=0.03, metadata={OMIT_DEFAULT: True})
    """The tendon strain of the ``strain`` slack rule (HillParams.tendon_strain)."""
    given_degrees: dict | None = field(default=None, compare=False, repr=False)
    """Angle field -> the degrees given to :meth:`from_degrees` (the grid's labels; not compared)."""

    def __post_init__(self):
        _check_size({name: getattr(self, name) for name in _SWEPT})  # before any work on the values
        for a in self.axes:
            object.__setattr__(self, a.name, _values(a.name, getattr(self, a.name)))
        hint = self.given_degrees is None  # made in radians, not by from_degrees
        object.__setattr__(self, "given_degrees", self._labels())
        check_convention(self.hill_convention, "hill_convention")
        from ..actuation import ARRANGEMENTS, SHARING_RULES

        for name, choices in (("arrangement", ARRANGEMENTS), ("sharing", SHARING_RULES)):
            value = getattr(self, name)
            if not isinstance(value, str) or value not in choices:
                raise ParameterError(name, value, f"must be one of {', '.join(choices)}")
        HillParams(slack=self.slack, tendon_strain=self.tendon_strain)  # their own checks
        object.__setattr__(self, "tendon_strain", float(self.tendon_strain))
        self._check_values(hint)

    def _labels(self) -> dict:
        """``given_degrees`` checked: per angle field, the labels that say more than
        :func:`~biped_hill.units.degrees` would, each kept only where it converts to its angle."""
        given = self.given_degrees or {}
        if not isinstance(given, dict):
            raise ParameterError("given_degrees", given, "must be a dict of angle field -> degrees")
        labels = {}
        for name in ANGLES:
            if getattr(self, name) is None:
                continue
            values = given.get(name)
            if values is None or isinstance(values, str | bytes) or np.ndim(values) != 1:
                continue
            shown = degrees_all(getattr(self, name), tuple(float(v) for v in values))
            if shown != degrees_all(getattr(self, name)):
                labels[name] = shown
        return labels

    def _check_values(self, hint: bool) -> None:
        """Every value through the parameter classes' own checks (``hint``: refuse an angle of more
        than a turn with a hint that the grid takes radians)."""
        for a in self.axes:
            if a.angle:
                _check_angles(a.name, getattr(self, a.name), hint)
        for a in self.axes:
            if not a.angle:
                for v in getattr(self, a.name):
                    _check_value(a.name, v)

    @property
    def axes(self) -> tuple:
        """The swept axes (:class:`~biped_hill.space.Axis`), in the order of the Dataset's dimensions."""
        return tuple(a for a in space.in_order() if getattr(self, a.name) is not None)

    @property
    def dims(self) -> tuple[str, ...]:
        """The Dataset's dimensions (:data:`DIMS`, after the template axes given)."""
        return tuple(a.dim for a in self.axes)

    @property
    def plan_axes(self) -> tuple:
        """The swept axes that change the plan (the template's and theta_knee), in order."""
        return tuple(a for a in self.axes if a.plans)

    @property
    def plan_shape(self) -> tuple[int, ...]:
        """Values per plan axis (the axes that need a plan of their own), in the grid's order."""
        return tuple(len(getattr(self, a.name)) for a in self.plan_axes)

    def plan_points(self) -> list[dict]:
        """Each plan point (axis name -> SI value: the template axes given, theta_knee), C order
        over :attr:`plan_axes`; a task's ``k`` indexes this list."""
        axes = self.plan_axes
        return [
            dict(zip(space.names(axes), v, strict=True))
            for v in itertools.product(*(getattr(self, a.name) for a in axes))
        ]

    @classmethod
    def from_degrees(cls, **values) -> SweepGrid:
        """Build from the paper's units: ``theta_knee``, ``theta_ex_knee`` and ``theta_ex_hip`` in
        degrees (kept as the grid's labels), every other field as in the constructor (SI, by name)."""
        known = [f.name for f in fields(cls) if f.name != "given_degrees"]
        for name in values:
            if name not in known:
                raise ParameterError(name, values[name], f"is not an axis of SweepGrid (one of {', '.join(known)})")
        _check_size({**{f.name: f.default for f in fields(cls)}, **values})  # before any work on the values
        given = {}
        for name in ANGLES:
            if values.get(name) is not None:
                given[name] = _values(name, values[name])
                values[name] = radians_all(given[name])
                if len(set(values[name])) != len(values[name]):
                    raise ParameterError(name, given[name], "values must be distinct (two are equal in radians)")
        return cls(**values, given_degrees=given)

    @classmethod
    def from_dict(cls, record: dict) -> SweepGrid:
        """The grid of a record :meth:`to_dict` wrote (angles in degrees; lists for tuples)."""
        if not isinstance(record, dict):
            raise ParameterError("record", record, "must be a dict of axis name -> values (SweepGrid.to_dict)")
        return cls.from_degrees(**{k: v if isinstance(v, str) else tuple(v) for k, v in record.items()})

    def to_dict(self) -> dict:
        """Every field but ``given_degrees`` by name, in the paper's units (angles in degrees, the
        grid's labels), as the files record it."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "given_degrees" or value is None:  # an axis not swept is not recorded
                continue
            if f.metadata.get(OMIT_DEFAULT) and value == f.default:  # the default files stay as they were
                continue
            if f.name in ANGLES:
                value = degrees_all(value, self.given_degrees.get(f.name))
            out[f.name] = value
        return out

    def coords(self) -> dict[str, tuple]:
        """Coordinate values per dimension name of the Dataset, in its units (:data:`UNITS`: angles
        in degrees)."""
        record = self.to_dict()
        return {a.dim: record[a.name] for a in self.axes}

    @property
    def shape(self) -> tuple[int, ...]:
        """Values per dimension of the sweep's Dataset."""
        return tuple(len(v) for v in self.coords().values())

    @property
    def size(self) -> int:
        """Gaits in the grid."""
        return int(np.prod(self.shape))

    def hill_sets(self):
        """Each muscle set's values of the Hill axes (k1, k2, c1, x_a0), C order."""
        return list(itertools.product(*(getattr(self, a.name) for a in space.axes_of("hill"))))

    def hill_params(self) -> list[HillParams]:
        """Each muscle set (:meth:`hill_sets`) as HillParams with the grid's convention."""
        fields_ = [a.field for a in space.axes_of("hill")]
        rule = dict(convention=self.hill_convention, slack=self.slack, tendon_strain=self.tendon_strain)
        return [HillParams(**dict(zip(fields_, v, strict=True)), **rule) for v in self.hill_sets()]

    def collapsed(self, inert) -> tuple[SweepGrid, dict]:
        """This grid with each axis of ``inert`` (axis names that move nothing for the grid's
        arrangement, :func:`~biped_hill.actuation.inert_geometry_fields`) that has more than one
        value cut to its first value, and the record of what was cut (empty: nothing was):
        ``{"axes": {name: values given, display unit}, "kept": {name: value kept}, "n_gaits_given":
        the size before, "reason": why}`` (:func:`collapse_text` says it in words)."""
        cut = [a for a in self.axes if a.name in set(inert) and len(getattr(self, a.name)) > 1]
        if not cut:
            return self, {}
        record = self.to_dict()
        values = {a.name: getattr(self, a.name)[:1] for a in cut}
        labels = {k: (v[:1] if k in values else v) for k, v in self.given_degrees.items()}
        grid = replace(self, **values, given_degrees=labels)
        kept = grid.to_dict()
        return grid, {
            "axes": {a.name: list(record[a.name]) for a in cut},
            "kept": {a.name: kept[a.name][0] for a in cut},
            "n_gaits_given": self.size,
            "reason": f"they move no muscle site of the {self.arrangement} arrangement",
        }

    def geometry_batch(self):
        """All (L_ex, theta_ex_knee, theta_ex_hip) combinations, C order (a
        :class:`~biped_hill.muscle.GeometryBatch`)."""
        from ..muscle import GeometryBatch  # here: the muscle layer needs Pinocchio, the grid does not

        l, k, h = (np.array(v) for v in (self.l_ex, self.theta_ex_knee, self.theta_ex_hip))
        L, K, H = np.meshgrid(l, k, h, indexing="ij")
        return GeometryBatch(L.ravel(), K.ravel(), H.ravel())


# Optimum's fields of the axes swept by default (the template's are in its ``template``), generated
# from the declaration in its order
_OptimumAxes = make_dataclass("_OptimumAxes", [(a.name, float) for a in space.AXES if a.swept], frozen=True)


@dataclass(frozen=True)
class Optimum(_OptimumAxes):
    """The feasible grid point with the smallest COT_Fh (SI: angles in rad, L_ex in m).

    One field per axis swept by default (:data:`biped_hill.space.AXES`: theta_knee, l_ex,
    theta_ex_knee, theta_ex_hip, k1, k2, c1, x_a0), then the scores. :attr:`point` gives the gait
    point, :attr:`template_point` the values of the template axes the sweep swept, and
    :meth:`to_dict` every field in the paper's units (angles in degrees), as the sweep's files and
    ``--json`` show them: the Dataset's labels (``given_degrees``, set by :func:`find_optimum`; not
    compared) where they convert to the angles exactly, else :func:`biped_hill.units.degrees`.

    ``anchor``, ``template``, ``clearance`` and ``hill_convention`` are the sweep's (``template``
    with the optimum's values of the swept template axes, named in ``template_axes``), so that
    ``run_gait(*optimum.params())`` plans the same gait as the sweep did (its feasibility
    rules are the sweep's ``rules`` attribute). ``arrangement`` and ``sharing`` are the sweep's
    muscles: pass them to :func:`~biped_hill.gait.run_gait` (``arrangement=``, ``sharing=``) to
    score the gait with them.
    """

    f_max: float
    cot_f: float
    cot_fh: float
    hill_convention: str = "physical"
    anchor: str = "hip"
    template: TemplateParams = field(default_factory=TemplateParams)
    clearance: float | None = None
    arrangement: str = "single"
    sharing: str = "min-tension2"
    given_degrees: dict | None = field(default=None, compare=False, repr=False)
    template_axes: tuple = field(default=(), compare=False, repr=False)
    objective: tuple | None = None  # (model, level) the optimum was chosen by; None: COT_Fh (work, contractile)
    cost: float | None = None  # its COT at the optimum (None for the default, cot_fh)
    slack: str = field(default="role", metadata={OMIT_DEFAULT: True})  # the sweep's slack rule
    tendon_strain: float = field(default=0.03, metadata={OMIT_DEFAULT: True})
    leg_reference: str = field(default="anchor", metadata={OMIT_DEFAULT: True})  # the sweep's body
    torso: str = field(default="held", metadata={OMIT_DEFAULT: True})

    def params(self) -> tuple[GaitParams, Geometry, HillParams]:
        """The gait (with the sweep's anchor, template, clearance and body), geometry and muscle of the optimum."""
        point = {a.name: getattr(self, a.name) for a in space.AXES if a.swept}
        gait = GaitParams(
            template=self.template,
            anchor=self.anchor,
            clearance=self.clearance,
            leg_reference=self.leg_reference,
            torso=self.torso,
        )
        hill = HillParams(convention=self.hill_convention, slack=self.slack, tendon_strain=self.tendon_strain)
        return space.apply(point, gait, Geometry(), hill)

    def _value(self, name: str) -> float:
        """Axis ``name``'s value, SI (a template axis from ``template``)."""
        a = space.axis(name)
        return getattr(self.template, a.field) if a.owner == "template" else getattr(self, name)

    def _degrees(self, name: str) -> float:
        """Axis ``name`` in its display unit (an angle in degrees: its label if that converts exactly)."""
        return space.axis(name).shown(self._value(name), (self.given_degrees or {}).get(name))

    @property
    def point(self) -> tuple[float, float, float, float]:
        """(theta_knee deg, L_ex m, theta_ex_knee deg, theta_ex_hip deg): the gait point in the paper's units."""
        return (self._degrees("theta_knee"), self.l_ex, self._degrees("theta_ex_knee"), self._degrees("theta_ex_hip"))

    @property
    def template_point(self) -> dict:
        """The swept template axes' values at the optimum, name -> value in the display unit
        (theta0 in degrees); empty when the sweep swept none."""
        return {name: self._degrees(name) for name in self.template_axes}

    def to_dict(self) -> dict:
        """Every field but ``given_degrees`` by name (the template as a dict), angles in degrees: the
        sweep's ``--json`` record; with swept template axes also ``template_point``."""
        out = asdict(self)
        del out["given_degrees"], out["template_axes"]
        for f in fields(self):  # the slack rule only when not the paper's: the default record stays as it was
            if f.metadata.get(OMIT_DEFAULT) and getattr(self, f.name) == f.default:
                del out[f.name]
        if self.objective is None:  # the default rule's record stays as it was
            del out["objective"], out["cost"]
        else:
            out["objective"] = {"model": self.objective[0], "level": self.objective[1]}
        for name in ANGLES:
            if space.axis(name).swept:
                out[name] = self._degrees(name)
        if self.template_axes:
            out["template_point"] = self.template_point
        return out


@dataclass(frozen=True, repr=False)
class SweepResult:
    """A finished sweep.

    Attributes
    ----------
    dataset : xarray.Dataset
    optimum : Optimum or None (None when no gait is feasible)
    n_gaits, n_feasible, n_failed : int
    elapsed : float
        Wall time of the computation, s.
    n_retry : int
        Gaits that failed for a reason outside the model (a file, memory): their tasks are
        not checkpointed, so ``resume_sweep`` computes them again.
    collapsed : dict
        The axes cut to one value because they move nothing for the arrangement
        (:meth:`SweepGrid.collapsed`; empty: none); ``n_gaits`` counts the distinct gaits computed.
    """

    dataset: object
    optimum: Optimum | None
    n_gaits: int
    n_feasible: int
    n_failed: int
    elapsed: float = field(default=0.0, compare=False)
    n_retry: int = 0
    collapsed: dict = field(default_factory=dict)  # axes that move nothing, cut (SweepGrid.collapsed)

    def _rows(self) -> list[tuple[str, str]]:
        o = self.optimum
        best = (
            "none feasible"
            if o is None
            else "theta_knee {:g} deg, L_ex {:g} m, theta_ex_knee {:g} deg, theta_ex_hip {:g} deg, ".format(*o.point)
            + "".join(f"{k} {v:g} {space.axis(k).display_unit}, " for k, v in o.template_point.items())
            + f"COT_Fh {o.cot_fh:.4f}"
        )
        return [
            ("gaits", str(self.n_gaits)),
            ("feasible", str(self.n_feasible)),
            ("failed", str(self.n_failed)),
            ("anchor", str(self.dataset.attrs.get("anchor", "hip"))),
            ("optimum", best),
        ]

    def __repr__(self) -> str:
        """Counts and the optimum (the table is ``dataset``)."""
        return short_repr("SweepResult", self._rows())

    def _repr_html_(self) -> str:
        return html_table("SweepResult", self._rows())


def find_optimum(ds, grid: SweepGrid | None = None, objective=None) -> Optimum | None:
    """The feasible, error-free gait with the smallest COT_Fh (or, for an ``objective``
    (model, level) other than ``("work", "contractile")``, the smallest ``COT_<level>_<model>``,
    which the Dataset must hold: ``run_sweep(cost=..., cost_level=...)`` computes it).

    Its angles are ``grid``'s radians when the sweep's grid is given (:func:`run_sweep` gives
    it), else those of the Dataset's labels (degrees; exact for a grid made in degrees, and to
    within a bit for one made in radians, whose labels no decimal may convert back to). The
    template axes the Dataset has as dimensions set the optimum's ``template``.
    """
    axes = [a for a in space.in_order() if a.dim in ds.dims]
    dims = tuple(a.dim for a in axes)
    if grid is not None and (dims != grid.dims or tuple(ds.sizes[d] for d in dims) != grid.shape):
        raise ParameterError("grid", grid.shape, f"does not match the Dataset's shape {dict(ds.sizes)}")
    ds = ds.transpose(*dims, ...)
    from ..costs import DEFAULT_OBJECTIVE, cot_variable

    default = objective is None or tuple(objective) == DEFAULT_OBJECTIVE
    name = "COT_Fh" if default else cot_variable(*objective)
    if name not in ds:
        raise ParameterError("cost", objective, f"the sweep did not compute {name} (run it with this --cost)")
    ok = ds["feasible"].values & (ds["error"].values == "") & np.isfinite(ds[name].values)
    if not ok.any():
        return None
    cot = np.where(ok, ds[name].values, np.inf)
    idx = np.unravel_index(int(np.argmin(cot)), cot.shape)
    point, labels = {}, {}
    for a, i in zip(axes, idx, strict=True):
        value = float(ds[a.dim].values[i])
        if a.angle:  # the radians the gait was computed with
            labels[a.name] = value
            value = getattr(grid, a.name)[i] if grid is not None else math.radians(value)
        point[a.name] = value
    base = TemplateParams(**json.loads(ds.attrs["template"])) if "template" in ds.attrs else TemplateParams()
    template = space.template_of(point, base)
    if "touchdown_xd0" in ds:  # a sweep at a running speed: the xd0 its optimum's plan point solved
        at = dict(zip(dims, idx, strict=True))
        template = replace(template, xd0=float(ds["touchdown_xd0"].isel({d: at[d] for d in ds["touchdown_xd0"].dims})))
    swept_template = tuple(a.name for a in axes if a.owner == "template")
    recorded = json.loads(ds.attrs["grid"]) if "grid" in ds.attrs else {}
    rule = {k: recorded[k] for k in ("slack", "tendon_strain") if k in recorded}
    return Optimum(
        **{a.name: point[a.name] for a in space.AXES if a.swept},
        f_max=float(ds["F_max"].values[idx]),
        cot_f=float(ds["COT_F"].values[idx]),
        cot_fh=float(ds["COT_Fh"].values[idx]),
        hill_convention=ds.attrs.get("hill_convention", "physical"),
        anchor=ds.attrs.get("anchor", "hip"),
        template=template,
        clearance=json.loads(ds.attrs["clearance"]) if "clearance" in ds.attrs else None,
        arrangement=ds.attrs.get("arrangement", "single"),
        sharing=ds.attrs.get("sharing", "min-tension2"),
        given_degrees=labels,
        template_axes=swept_template,
        objective=None if default else tuple(objective),
        cost=None if default else float(ds[name].values[idx]),
        **rule,
        **(json.loads(ds.attrs["body"]) if "body" in ds.attrs else {}),
    )


def collapse_text(record: dict) -> str:
    """One sentence saying which axes a sweep collapsed (a :meth:`SweepGrid.collapsed` record)
    and what its gait count means; empty for an empty record."""
    if not record:
        return ""
    axes = record["axes"]
    unit = lambda n: space.axis(n).display_unit  # noqa: E731
    shown = lambda vals: " ".join(f"{v:g}" for v in vals)  # noqa: E731
    cut = "; ".join(f"{n} {shown(vals)} {unit(n)} -> {record['kept'][n]:g} {unit(n)}" for n, vals in axes.items())
    size = record["n_gaits_given"]
    for vals in axes.values():
        size //= len(vals)
    return (
        f"collapsed {', '.join(axes)} ({cut}): {record['reason']}, so each of their values gives the same gaits; "
        f"{size} distinct gaits computed instead of {record['n_gaits_given']} ({record['n_gaits_given'] // size} "
        "copies of each)"
    )
