"""The robot: the biped5 URDF, its Pinocchio model, and planar kinematics with derivatives.

Configuration layout (nq = nv = 6), the same for positions q, velocities v, accelerations
a and jerks j::

    q = [x_E, z_E, phi_th1, beta_1, phi_th2, beta_2]

``x_E, z_E`` is the hip (torso origin) in metres; ``phi_th`` the absolute thigh angle from
the downward vertical (positive: knee ahead of the hip) and ``beta`` the knee flexion
``phi_th - phi_sh`` (positive: knee forward), in radians. Leg 1 is the stance leg of the
planned step. The torso never rotates. The first ``N_BASE`` (2) coordinates are the unactuated
translating base (``BASE``), the rest the actuated joints (``JOINTS``).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import jets
from .errors import ModelError, ParameterError

JOINT_NAMES = ("base_x", "base_z", "hip_1", "knee_1", "hip_2", "knee_2")
TOE_FRAMES = ("toe_1", "toe_2")
# index of each named coordinate in q
IX, IZ, HIP1, KNEE1, HIP2, KNEE2 = range(6)
N_BASE = 2  # x_E, z_E: the unactuated translating base
BASE = slice(0, N_BASE)
JOINTS = slice(N_BASE, 6)
# PlanarChain.sign each joint kind needs: the hip angle is the thigh angle (axis -y), the knee
# angle the flexion phi_th - phi_sh (axis +y)
AXIS_SIGN = {"hip": 1.0, "knee": -1.0}
AXIS_TEXT = {1.0: "0 -1 0", -1.0: "0 1 0"}
AXIS_MEANING = {
    "hip": "the angle is the thigh angle from the downward vertical, positive with the knee ahead",
    "knee": "the angle is the knee flexion, positive with the knee forward",
}


PITCH_JOINT = "base_pitch"  # the torso's pitch, a revolute joint of the base (biped5_free.urdf)


def default_urdf_path() -> Path:
    """Path of the shipped ``biped5.urdf`` (package data, via importlib.resources)."""
    return Path(str(resources.files("biped_hill").joinpath("models/biped5.urdf")))


def free_urdf_path() -> Path:
    """Path of the shipped ``biped5_free.urdf``: biped5 with the torso's pitch ``base_pitch`` free."""
    return Path(str(resources.files("biped_hill").joinpath("models/biped5_free.urdf")))


@dataclass(frozen=True, kw_only=True)
class PlanarChain:
    """Planar (x-z) description of a Pinocchio kinematic tree, read from the model.

    Supports prismatic joints along x or z and revolute joints about +-y with joint
    placements that do not rotate; ``sign`` is +1 when the joint angle turns a link's
    distal end toward +x from the downward vertical (axis -y), -1 for axis +y.
    """

    parent: tuple[int, ...]
    kind: tuple[str, ...]  # "px", "pz", "r" per joint (index 0 = universe, unused)
    sign: tuple[float, ...]
    idx_q: tuple[int, ...]
    placement: np.ndarray  # (njoints, 2) translation (x, z) in the parent frame
    mass: np.ndarray  # (njoints,)
    lever: np.ndarray  # (njoints, 2) body COM in the joint frame
    total_mass: float

    @classmethod
    def from_model(cls, model: pin.Model) -> PlanarChain:
        parent, kind, sign, idx_q = [0], ["universe"], [0.0], [-1]
        placement = np.zeros((model.njoints, 2))
        lever = np.zeros((model.njoints, 2))
        mass = np.zeros(model.njoints)
        for i in range(1, model.njoints):
            joint = model.joints[i]
            name = model.names[i]
            short = joint.shortname()
            if short == "JointModelPX":
                k, s = "px", 0.0
            elif short == "JointModelPZ":
                k, s = "pz", 0.0
            elif short == "JointModelRY":
                k, s = "r", -1.0
            elif short == "JointModelRevoluteUnaligned":
                axis = np.asarray(joint.extract().axis).ravel()
                if not np.allclose(np.abs(axis), [0.0, 1.0, 0.0]):
                    raise ModelError(f"joint {name}: revolute axis {axis.tolist()} is not +-y (planar model)")
                k, s = "r", (1.0 if axis[1] < 0 else -1.0)
            else:
                raise ModelError(f"joint {name}: type {short} is not planar (x/z prismatic or y revolute)")
            m = model.jointPlacements[i]
            if not np.allclose(m.rotation, np.eye(3)) or abs(m.translation[1]) > 1e-12:
                raise ModelError(f"joint {name}: placement leaves the x-z plane or rotates")
            inertia = model.inertias[i]
            if abs(inertia.lever[1]) > 1e-12:
                raise ModelError(f"body of joint {name}: centre of mass off the x-z plane")
            parent.append(model.parents[i])
            kind.append(k)
            sign.append(s)
            idx_q.append(model.idx_qs[i])
            placement[i] = m.translation[[0, 2]]
            lever[i] = inertia.lever[[0, 2]]
            mass[i] = inertia.mass
        return cls(
            parent=tuple(parent),
            kind=tuple(kind),
            sign=tuple(sign),
            idx_q=tuple(idx_q),
            placement=placement,
            mass=mass,
            lever=lever,
            total_mass=float(mass.sum()),
        )


def _rotate(phi, b: np.ndarray, sc=None) -> tuple:
    """A vector ``b = (x, z)`` fixed in a link at angle ``phi``, expressed in the world.

    ``sc`` = (sin phi, cos phi) when already known. A zero component of ``b`` is left out (the
    products it would add are exact zeros).
    """
    if sc is not None:
        s, c = sc
    elif isinstance(phi, float):
        s, c = math.sin(phi), math.cos(phi)
    else:
        s, c = jets.sincos(phi)
    bx, bz = b
    if bx == 0.0:
        return s * -bz, c * bz
    if bz == 0.0:
        return c * bx, s * bx
    return c * bx - s * bz, s * bx + c * bz


def joint_kinematics(chain: PlanarChain, q: jets.Jet) -> tuple[list, list]:
    """Positions and link angles of every joint frame, with time derivatives.

    Parameters
    ----------
    chain : PlanarChain
    q : Jet, d of shape (order + 1, n_samples, nq)

    Returns
    -------
    pos : list of (Jet, Jet), the (x, z) of each joint frame origin, m
    phi : list of Jet or float, the absolute angle of each joint frame, rad
    trig : list of (sin phi, cos phi)
    """
    pos: list = [(0.0, 0.0)]
    phi: list = [0.0]
    trig: list = [(0.0, 1.0)]  # (sin, cos) of each frame's angle, computed once
    for i in range(1, len(chain.parent)):
        p = chain.parent[i]
        bx, bz = chain.placement[i]
        if bx or bz:
            dx, dz = _rotate(phi[p], chain.placement[i], trig[p])
            x, z = pos[p][0] + dx, pos[p][1] + dz
        else:  # a joint at its parent's origin
            x, z = pos[p]
        qi = q[:, chain.idx_q[i]]
        angle, sc = phi[p], trig[p]
        if chain.kind[i] in ("px", "pz"):
            ux, uz = _rotate(phi[p], np.array([1.0, 0.0] if chain.kind[i] == "px" else [0.0, 1.0]), trig[p])
            x, z = x + qi * ux, z + qi * uz
        else:
            angle = qi * chain.sign[i] + phi[p]
            sc = jets.sincos(angle)
        pos.append((x, z))
        phi.append(angle)
        trig.append(sc)
    return pos, phi, trig


def link_coms(chain: PlanarChain, q: jets.Jet) -> tuple[list, list]:
    """Each massive link's centre of mass (x, z) with its time derivatives, m, and every joint
    frame's angle (:func:`joint_kinematics`' ``phi``), from one kinematics pass.

    Returns
    -------
    coms : list of (int, Jet, Jet), (joint id, x, z) of each link of non-zero mass
    phi : list of Jet or float
    """
    pos, phi, trig = joint_kinematics(chain, q)
    coms = []
    for i in range(1, len(chain.parent)):
        if chain.mass[i] == 0.0:
            continue
        dx, dz = _rotate(phi[i], chain.lever[i], trig[i])
        coms.append((i, pos[i][0] + dx, pos[i][1] + dz))
    return coms, phi


def links_com(chain: PlanarChain, coms: list) -> tuple[jets.Jet, jets.Jet]:
    """Centre of mass (x, z) of the whole model from :func:`link_coms`' ``coms``, m."""
    cx = cz = 0.0
    for i, x, z in coms:
        cx = cx + x * chain.mass[i]
        cz = cz + z * chain.mass[i]
    return cx / chain.total_mass, cz / chain.total_mass


def com_jet(chain: PlanarChain, q: jets.Jet) -> tuple[jets.Jet, jets.Jet]:
    """Centre of mass (x, z) of the whole model with its time derivatives, m."""
    return links_com(chain, link_coms(chain, q)[0])


def frame_jets(model: pin.Model, chain: PlanarChain, frame_ids, q: jets.Jet) -> list[tuple[jets.Jet, jets.Jet]]:
    """Positions (x, z) of several frames with their time derivatives, m (one kinematics pass)."""
    pos, phi, trig = joint_kinematics(chain, q)
    out = []
    for frame_id in frame_ids:
        frame = model.frames[frame_id]
        j = frame.parentJoint
        dx, dz = _rotate(phi[j], frame.placement.translation[[0, 2]], trig[j])
        out.append((pos[j][0] + dx, pos[j][1] + dz))
    return out


def frame_jet(model: pin.Model, chain: PlanarChain, frame_id: int, q: jets.Jet) -> tuple[jets.Jet, jets.Jet]:
    """Position (x, z) of a frame with its time derivatives, m."""
    return frame_jets(model, chain, [frame_id], q)[0]


@dataclass(frozen=True, kw_only=True)
class Robot:
    """A loaded robot: one Pinocchio model and one reused Data.

    Attributes
    ----------
    model, data : pin.Model, pin.Data
        Build once; every algorithm of the package reuses ``data``.
    urdf_path : Path or None
        The URDF it was loaded from (None for a model handed over in memory).
    toe_ids : tuple of int
        Frame ids of toe_1 and toe_2.
    chain : PlanarChain
        Planar kinematics read from the model (for analytic derivatives of positions).
    link_length : float
        Thigh and shin length l, m (equal for every link of the legs).
    mass : float
        Total mass M, kg.
    visual_model : pin.GeometryModel or None
        The visual geometry handed over with the model (a RobotWrapper's), else None (read from the
        URDF when the replay needs it, :meth:`visuals`).
    pitch_model : pin.Model or None
        The model with the torso's pitch free (a revolute ``base_pitch`` after ``base_z``) when the
        loaded URDF has that joint (this robot's model then has it locked at 0), else None
        (:meth:`free_torso_model` then reads the shipped variant or refuses).
    """

    def __repr__(self) -> str:
        """The source, mass and link length only (the Pinocchio model is in ``model``)."""
        source = self.urdf_path.name if self.urdf_path is not None else f"model '{self.model.name}'"
        return (
            f"Robot({source}, nq={self.model.nq}, mass={self.mass:.6g} kg, link_length={self.link_length:.6g} m, "
            f"visuals={self.visual_model is not None or self.urdf_path is not None})"
        )

    model: pin.Model
    data: pin.Data
    urdf_path: Path
    toe_ids: tuple[int, int]
    chain: PlanarChain
    link_length: float
    mass: float
    visual_model: pin.GeometryModel | None = None
    pitch_model: pin.Model | None = None

    def free_torso_model(self) -> pin.Model:
        """The model with the torso's pitch free (``base_pitch`` after ``base_z``), for ``--torso free``.

        The one the robot was loaded with when its URDF has ``base_pitch`` (this robot is then
        that model with the pitch locked at 0); for the shipped biped5 the shipped variant
        biped5_free.urdf. Raises ModelError (one line) for any other model.
        """
        if self.pitch_model is not None:
            return self.pitch_model
        if self.urdf_path is not None and self.urdf_path == default_urdf_path():
            return pin.buildModelFromUrdf(str(free_urdf_path()))
        where = self.urdf_path if self.urdf_path is not None else "this model"
        raise ModelError(
            f"{where}: --torso free needs a revolute joint '{PITCH_JOINT}' (axis -y) between base_z and the torso, "
            f"and this model has none (the shipped model's variant is {free_urdf_path().name})"
        )

    def visuals(self) -> pin.GeometryModel:
        """The visual geometry: the one handed over with the model, else read from the URDF.

        Raises ModelError when there is neither (a bare ``pin.Model``).
        """
        if self.visual_model is not None:
            return self.visual_model
        if self.urdf_path is None:
            raise ModelError("robot: no visual geometry (load it from a URDF or a RobotWrapper to display it)")
        package_dirs = [str(self.urdf_path.parent)]
        return pin.buildGeomFromUrdf(self.model, str(self.urdf_path), pin.GeometryType.VISUAL, None, package_dirs)


class _Captured:
    text = ""


@contextlib.contextmanager
def _captured_stderr():
    """Capture what C++ code writes to file descriptor 2 (urdfdom reports its errors there)."""
    out = _Captured()
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield out
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            out.text = tmp.read().decode("utf-8", errors="replace")


def _link_of_joint(model: pin.Model, joint: int) -> str:
    """The name of the link a joint moves (its body frame)."""
    for frame in model.frames:
        if frame.parentJoint == joint and frame.type == pin.FrameType.BODY:
            return frame.name
    return model.names[joint]


def _require(cond: bool, path: Path, message: str):
    if not cond:
        raise ModelError(f"{path}: {message}")


def _check_urdf_numbers(tree, path: Path) -> None:
    """Masses and inertias as written: Pinocchio reads 'nan' or 'inf' without complaint."""
    for link in tree.getroot().iter("link"):
        name = link.get("name")
        for tag, attrs in (("mass", ("value",)), ("inertia", ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))):
            for element in link.findall(f"inertial/{tag}"):
                for attr in attrs:
                    text = element.get(attr)
                    try:
                        ok = text is None or math.isfinite(float(text))
                    except ValueError:
                        ok = False
                    _require(ok, path, f"link {name} has {tag} {attr} = {text!r} (must be a finite number)")


def _check_meshes(tree, path: Path) -> None:
    """Every mesh file a visual or collision names must exist (replay loads them)."""
    for mesh in tree.getroot().iter("mesh"):
        name = mesh.get("filename") or ""
        if name.startswith("package://"):
            continue  # resolved through ROS package paths, which this package does not know
        file = Path(name.removeprefix("file://"))
        file = file if file.is_absolute() else path.parent / file
        _require(file.is_file(), path, f"mesh file {name!r} not found (looked for {file})")


def robot_or_shipped(robot) -> Robot:
    """``robot`` if it is a Robot, the shipped biped5 (:func:`load_robot`) when None.

    Every public function takes its model as the keyword ``robot=`` with this default; anything
    else is one ParameterError naming ``robot``.
    """
    if robot is None:
        return load_robot()
    if not isinstance(robot, Robot):
        raise ParameterError("robot", robot, f"must be a Robot (biped_hill.load_robot), not {type(robot).__name__}")
    return robot


def load_robot(source=None) -> Robot:
    """Load the biped into Pinocchio and check it.

    Parameters
    ----------
    source : None, str or Path, pin.Model, pinocchio.RobotWrapper or Robot
        None: the shipped biped5.urdf; a path: a URDF file; a ``pin.Model`` (copied; no
        visuals); a ``RobotWrapper`` (its model copied, its visual model kept for replay);
        a Robot is returned as it is.

    Raises
    ------
    ModelError
        One line naming the file (or the model) and the problem when the file is missing,
        not a URDF, or the model lacks a joint, a toe frame or the expected leg geometry.
    """
    if isinstance(source, Robot):
        return source
    if isinstance(source, pin.RobotWrapper):
        return _checked(pin.Model(source.model), f"model '{source.model.name}'", None, source.visual_model)
    if isinstance(source, pin.Model):
        return _checked(pin.Model(source), f"model '{source.name}'", None, None)
    if source is not None and not isinstance(source, str | os.PathLike):
        raise ModelError(f"robot: expected a URDF path, a pin.Model or a RobotWrapper, got {type(source).__name__}")
    path = Path(source) if source is not None else default_urdf_path()
    _require(not path.is_dir(), path, "is a folder, not a URDF file")
    _require(path.is_file(), path, "no such file")
    try:
        tree = ET.parse(path)
    except ET.ParseError as exc:
        raise ModelError(f"{path}: not valid XML ({exc})") from None
    except OSError as exc:
        raise ModelError(f"{path}: cannot read ({exc.strerror or exc})") from None
    _check_urdf_numbers(tree, path)
    _check_meshes(tree, path)
    with _captured_stderr() as captured:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except Exception:  # pinocchio raises with multi-line text; urdfdom explains on stderr
            model = None
    if model is None:
        why = [ln.strip() for ln in captured.text.splitlines() if ln.strip().startswith("Error:")]
        detail = why[0].removeprefix("Error:").strip() if why else "not a URDF model"
        raise ModelError(f"{path}: Pinocchio cannot load it: {detail}")
    return _checked(model, path, path, None)


def _lock_pitch(model: pin.Model, path) -> tuple[pin.Model, pin.Model | None]:
    """A model with the torso's pitch joint: (the model with it locked at 0, the model itself);
    any other model: (it, None)."""
    if not model.existJointName(PITCH_JOINT):
        return model, None
    names = tuple(model.names[1:])
    want = JOINT_NAMES[:2] + (PITCH_JOINT,) + JOINT_NAMES[2:]
    _require(names == want, path, f"joints must be {list(want)} in this order, found {list(names)}")
    pitch = model.joints[model.getJointId(PITCH_JOINT)]
    axis = np.asarray(pitch.extract().axis).ravel() if pitch.shortname() == "JointModelRevoluteUnaligned" else None
    ok = axis is not None and np.allclose(axis, [0.0, -1.0, 0.0])
    _require(ok, path, f"joint {PITCH_JOINT} must be revolute, axis 0 -1 0")
    locked = pin.buildReducedModel(model, [model.getJointId(PITCH_JOINT)], pin.neutral(model))
    return locked, model


def _checked(model: pin.Model, path, urdf_path: Path | None, visual_model) -> Robot:
    """The Robot of a Pinocchio model after every check (``path`` names it in errors)."""
    model, pitch_model = _lock_pitch(model, path)
    if pitch_model is not None:
        visual_model = None  # its geometry hangs on the free model's joints; replay reads the URDF
    names = tuple(model.names[1:])
    _require(names == JOINT_NAMES, path, f"joints must be {list(JOINT_NAMES)} in this order, found {list(names)}")
    for name in TOE_FRAMES:
        _require(model.existFrame(name), path, f"missing toe frame '{name}'")
    try:
        chain = PlanarChain.from_model(model)
    except ModelError as exc:
        raise ModelError(f"{path}: {exc}") from None
    _require(chain.kind[1:3] == ("px", "pz"), path, "base_x and base_z must be prismatic along x and z")
    for i in range(3, model.njoints):
        _require(chain.kind[i] == "r", path, f"joint {model.names[i]} must be revolute about y")
    # the plan writes q in the package's convention (hip = thigh angle, knee = flexion); an
    # equivalent robot with a flipped axis would be driven mirror-wise, so it is refused
    for i in range(3, model.njoints):
        want = AXIS_SIGN[model.names[i].split("_")[0]]
        if chain.sign[i] != want:
            _require(
                False,
                path,
                f"joint {model.names[i]} has axis {AXIS_TEXT[-want]}; this package needs axis {AXIS_TEXT[want]} "
                f"({AXIS_MEANING[model.names[i].split('_')[0]]})",
            )
    for i in range(2, model.njoints):
        inertia = model.inertias[i]
        link = _link_of_joint(model, i)
        _require(inertia.mass > 0, path, f"link {link} has mass {inertia.mass:g} kg (must be > 0)")
        moments = np.linalg.eigvalsh(inertia.inertia)
        _require(
            bool(np.all(moments > 0)),
            path,
            f"link {link} has a zero or negative inertia (principal moments {np.round(moments, 9).tolist()} kg m^2)",
        )
    toe_ids = tuple(model.getFrameId(n) for n in TOE_FRAMES)
    # hips at the torso origin; knees and toes straight below their parent joints
    l = float(np.linalg.norm(chain.placement[4]))
    for i in (3, 5):
        _require(np.allclose(chain.placement[i], 0.0), path, f"joint {model.names[i]} must sit at the torso origin")
    below = [chain.placement[i] for i in (4, 6)] + [model.frames[f].placement.translation[[0, 2]] for f in toe_ids]
    for p in below:
        _require(
            np.allclose(p, [0.0, -l], atol=1e-9),
            path,
            f"thighs and shins must be equal links along -z of length {l}, found offset {p.tolist()}",
        )
    for f in toe_ids:
        _require(model.frames[f].parentJoint in (4, 6), path, "toe frames must hang from the knee joints' shins")
    return Robot(
        model=model,
        data=model.createData(),
        urdf_path=urdf_path,
        toe_ids=toe_ids,
        chain=chain,
        link_length=l,
        mass=float(pin.computeTotalMass(model)),
        visual_model=visual_model,
        pitch_model=pitch_model,
    )
