"""A robot's URDF made ready for MuJoCo: meshes resolved one by one (``package://`` paths, by yourdfpy's
filename handlers and the spec's package folders), formats MuJoCo cannot read converted with trimesh
(COLLADA through pycollada, the ``meshes`` extra), ASCII STL rewritten as binary, meshes MuJoCo rejects
replaced by their convex hull, invalid inertias replaced, the base re-oriented (``base_rpy``), and every
repair listed as a note (``robot check``)."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from gaitref.robot import Robot

#: Mesh formats MuJoCo reads; others (COLLADA .dae, ...) are converted with trimesh (.dae needs pycollada).
MUJOCO_MESH_SUFFIXES = (".stl", ".obj", ".msh")


#: Radius [m, as a fraction of the standing base height] of the solid sphere that replaces an invalid inertia.
_REPAIR_RADIUS = 0.1


_REPAIR_MASS_KG = 1e-3


def resolve_mesh(filename: str, urdf_path: Path, package_dirs: tuple[Path, ...] = ()) -> Path | None:
    """The file a URDF mesh ``filename`` names, or None if it does not exist.

    ``package://pkg/rel`` is looked for first in the spec's package folders (as ``pkg/rel`` and ``rel``);
    then yourdfpy's filename handlers resolve it as URDF tools do: relative to the URDF's folder and each
    folder above it, with the ``package://pkg/`` or ``file://`` directive removed (which also finds ``rel``
    under a folder named ``pkg``); last, ``pkg/rel`` under a folder above the URDF (a workspace whose
    packages sit beside the URDF's)."""
    import logging

    from yourdfpy import filename_handler_magic

    urdf_dir = Path(urdf_path).parent
    rel = filename[len("package://"):] if filename.startswith("package://") else None
    firsts = [Path(d) / r for d in package_dirs for r in (rel, rel.partition("/")[2])] if rel else []
    found = next((c for c in firsts if c.is_file()), None)
    if found is None:
        handler_log = logging.getLogger("yourdfpy.urdf")
        level = handler_log.level
        handler_log.setLevel(logging.ERROR)  # it warns on stderr for every name it cannot resolve
        try:
            found = Path(filename_handler_magic(filename, dir=str(urdf_dir)))
        finally:
            handler_log.setLevel(level)
        if not found.is_absolute() or not found.is_file():  # a relative answer is relative to the cwd: not ours
            found = next((a / rel for a in [urdf_dir, *urdf_dir.parents] if rel and (a / rel).is_file()), None)
    return found.resolve() if found is not None else None


def _converted_mesh(path: Path) -> Path | None:
    """``path`` converted to STL in gaitref's cache (trimesh, pycollada for .dae), or None if it cannot be read."""
    import trimesh

    out = _cached_stl(path)
    if not out.is_file():
        try:
            mesh = trimesh.load(str(path), force="mesh")
            if path.suffix.lower() == ".dae":
                mesh.apply_transform(_collada_to_z_up(path))
        except Exception:  # noqa: BLE001 - trimesh/pycollada raise assorted errors for files they cannot read
            return None
        _write_cached(out, trimesh.exchange.stl.export_stl(mesh))
    return out


def _collada_to_z_up(path: Path) -> np.ndarray:
    """The 4x4 transform that puts a COLLADA file's geometry in metres, z up, as URDF tools read it
    (assimp applies ``<unit meter>`` and ``<up_axis>``; trimesh keeps the raw coordinates): Y_UP maps
    (x, y, z) to (x, -z, y), X_UP maps it to (-y, x, z). The asset's unit and up axis are pycollada's."""
    import collada

    asset = collada.Collada(str(path), ignore=[collada.common.DaeError]).assetInfo
    T = np.eye(4)
    unit = asset.unitmeter if asset.unitmeter and asset.unitmeter > 0 else 1.0
    axis = {collada.asset.UP_AXIS.X_UP: "X", collada.asset.UP_AXIS.Z_UP: "Z"}.get(asset.upaxis, "Y")
    R = {"X": np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]), "Y": np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]),
         "Z": np.eye(3)}[axis]
    T[:3, :3] = R * float(unit)
    return T


def _cached_stl(path: Path, kind: str = "z") -> Path:
    """Where gaitref's cache keeps the STL made from mesh ``path`` (named by its content's hash and ``kind``:
    ``"z"`` converted to metres and z up (:func:`_collada_to_z_up`; files made before that are not reused),
    ``"hull"`` its convex hull)."""
    import hashlib

    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "gaitref" / "meshes"
    return cache / f"{path.stem}-{hashlib.sha256(path.read_bytes()).hexdigest()[:16]}-{kind}.stl"


def _write_cached(out: Path, data: bytes) -> None:
    from gaitref.atomic import write_bytes_atomic

    out.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(out, data)


def binary_stl(triangles: np.ndarray) -> bytes:
    """Binary STL of ``triangles`` ``(n, 3, 3)`` [m] (trimesh; normals from the vertex order)."""
    import trimesh

    tri = np.asarray(triangles, dtype=float).reshape(-1, 3, 3)
    mesh = trimesh.Trimesh(**trimesh.triangles.to_kwargs(tri), process=False)
    return trimesh.exchange.stl.export_stl(mesh)


def _is_ascii_stl(path: Path) -> bool:
    with open(path, "rb") as f:
        head = f.read(512)
    return head.lstrip().startswith(b"solid") and b"facet" in head


def _binary_stl(path: Path) -> Path:
    """An ASCII STL rewritten as binary STL in gaitref's cache (read and written by trimesh)."""
    import trimesh

    out = _cached_stl(path)
    if not out.is_file():
        _write_cached(out, trimesh.exchange.stl.export_stl(trimesh.load(str(path), file_type="stl", process=False)))
    return out


#: Collision meshes MuJoCo refused to compile in this process ("mesh volume is too small"); prepare_urdf_file
#: replaces them by their convex hull (see :func:`compile_repairing_meshes`).
_REJECTED_MESHES: set[Path] = set()
_MAX_MESH_REPAIRS = 8
#: A rejected mesh whose convex hull is smaller than this [m^3] (a 0.1 mm cube) is left out instead.
_MIN_HULL_VOLUME_M3 = 1e-12


def _convex_hull_mesh(path: Path) -> Path | None:
    """The convex hull of mesh ``path`` as binary STL in gaitref's cache (trimesh), or None if it cannot be
    read or its hull has no volume either."""
    try:
        import trimesh

        out = _cached_stl(path, "hull")
        if not out.is_file():
            hull = trimesh.load(str(path), force="mesh").convex_hull
            if not hull.volume > _MIN_HULL_VOLUME_M3:
                return None
            _write_cached(out, trimesh.exchange.stl.export_stl(hull))
        return out
    except Exception:  # noqa: BLE001 - trimesh raises assorted errors for files it cannot read
        return None


def compile_repairing_meshes(urdf_path: Path, package_dirs: tuple[Path, ...], compile_fn):  # noqa: ANN001, ANN201
    """``compile_fn()``, retried after each MuJoCo error ``mesh volume is too small: NAME``: the collision meshes
    of the URDF named NAME join the meshes :func:`prepare_urdf_file` replaces by their convex hull (MuJoCo
    collides with a mesh's convex hull, so this changes no contact; the URDF gives the inertia). Other
    errors propagate."""
    import re

    from gaitref.urdf import read_urdf_xml

    for _ in range(_MAX_MESH_REPAIRS):
        try:
            return compile_fn()
        except ValueError as e:
            m = re.search(r"mesh volume is too small: (\S+)", str(e))
            if m is None:
                raise
            paths = {resolve_mesh(el.get("filename", ""), urdf_path, package_dirs)
                     for el in read_urdf_xml(urdf_path).iter("mesh")}
            named = {p for p in paths if p is not None and p.stem == m.group(1)} - _REJECTED_MESHES
            if not named:
                raise
            _REJECTED_MESHES.update(named)
    return compile_fn()


def _listing(items: list[str], most: int = 6) -> str:
    return "; ".join(items[:most]) + (f"; and {len(items) - most} more" if len(items) > most else "")


def _inertia_problem(inertial: ET.Element | None) -> str | None:
    """Why a link's <inertial> would make MuJoCo refuse a moving body (None: it is fine)."""
    if inertial is None:
        return "no <inertial> (mass 0)"
    mass_el, inertia_el = inertial.find("mass"), inertial.find("inertia")
    try:
        mass = float(mass_el.get("value")) if mass_el is not None else 0.0
        keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        el = {k: float(inertia_el.get(k, 0.0)) for k in keys} if inertia_el is not None else dict.fromkeys(keys, 0.0)
    except (TypeError, ValueError):
        return "a non-numeric mass or inertia"
    if not mass > 1e-9:
        return f"mass {mass:g} kg"
    M = np.array([[el["ixx"], el["ixy"], el["ixz"]], [el["ixy"], el["iyy"], el["iyz"]],
                  [el["ixz"], el["iyz"], el["izz"]]])
    eig = np.linalg.eigvalsh(M) if np.all(np.isfinite(M)) else np.array([np.nan])
    if not np.all(eig > 1e-12):
        return f"inertia not positive definite (principal moments {', '.join(f'{e:.2g}' for e in eig)} kg m^2)"
    return None


def prepare_urdf(robot: Robot) -> tuple[str, list[str]]:
    """The URDF text MuJoCo compiles for ``robot``, and notes on what was changed (:func:`prepare_urdf_file`)."""
    return prepare_urdf_file(robot.spec.urdf_path, robot.spec.package_dirs, robot.spec.base_link,
                             _REPAIR_RADIUS * float(robot.standing_configuration()[2]), base_rpy=robot.spec.base_rpy)


def prepare_urdf_file(urdf_path: Path, package_dirs: tuple[Path, ...], base_link: str | None,
                      repair_radius_m: float, *, base_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0),
                      ) -> tuple[str, list[str]]:
    """The URDF text MuJoCo compiles, and notes on what was changed to make it compile.

    - with a ``base_rpy``, the base link is re-expressed in gaitref's base frame (:mod:`gaitref.urdf`);
    - visuals are removed (the scene collides and renders with the collision geometry);
    - every collision mesh is resolved by its own path (:func:`resolve_mesh`), formats MuJoCo cannot
      read are converted to STL with trimesh (.dae with pycollada), and a mesh that cannot be found or
      read is left out (its link keeps its other collision geometry);
    - an ASCII STL is rewritten as binary STL (MuJoCo reads binary STL only);
    - a mesh MuJoCo refused in this process ("mesh volume is too small", :func:`compile_repairing_meshes`)
      is replaced by its convex hull, or left out where that has no volume either;
    - a moving link with no mass, or any link with an inertia that is not positive definite, gets a solid
      sphere's (its own mass, or 1 g; radius 10 % of the standing height, about a limb segment's), listed in the notes.
    """
    from gaitref.urdf import read_urdf_xml

    root = read_urdf_xml(urdf_path)
    if any(base_rpy) and base_link is not None:
        from gaitref.urdf import reorient_base

        reorient_base(root, base_link, base_rpy)
    notes: list[str] = []
    missing, unreadable, converted, rewritten, hulled, dropped = [], [], [], [], [], []
    for link in root.iter("link"):
        for v in link.findall("visual"):
            link.remove(v)
        for c in link.findall("collision"):
            mesh = c.find("geometry/mesh")
            if mesh is None:
                continue
            name = mesh.get("filename", "")
            path = resolve_mesh(name, urdf_path, package_dirs)
            if path is not None and path in _REJECTED_MESHES:
                hull = _convex_hull_mesh(path)
                (hulled if hull is not None else dropped).append(f"{link.get('name')}: {path.name}")
                path = hull
            elif path is not None and path.suffix.lower() == ".stl" and _is_ascii_stl(path):
                path = _binary_stl(path)  # MuJoCo reads binary STL only
                rewritten.append(f"{link.get('name')}: {Path(name).name}")
            elif path is not None and path.suffix.lower() not in MUJOCO_MESH_SUFFIXES:
                new = _converted_mesh(path)
                (converted if new is not None else unreadable).append(f"{link.get('name')}: {path.name}")
                path = new
            elif path is None:
                missing.append(f"{link.get('name')}: {name}")
            if path is None:
                link.remove(c)
            else:
                mesh.set("filename", str(path))
    if missing:
        notes.append(f"{len(missing)} collision mesh(es) not found, left out: {_listing(missing)}")
    if unreadable:
        notes.append(f"{len(unreadable)} collision mesh(es) in a format MuJoCo cannot read, left out (pip install "
                     f"'gaitref[meshes]' converts them): {_listing(unreadable)}")
    if converted:
        notes.append(f"{len(converted)} collision mesh(es) converted to STL with trimesh: {_listing(converted)}")
    if rewritten:
        notes.append(f"{len(rewritten)} ASCII STL mesh(es) rewritten as binary STL: {_listing(rewritten)}")
    if hulled:
        notes.append(f"{len(hulled)} collision mesh(es) MuJoCo rejects (\"mesh volume is too small\": open or "
                     f"inconsistently wound) replaced by their convex hull, which MuJoCo collides with anyway: "
                     f"{_listing(hulled)}")
    if dropped:
        notes.append(f"{len(dropped)} collision mesh(es) MuJoCo rejects (\"mesh volume is too small\") with a convex "
                     f"hull of no volume either, left out: {_listing(dropped)}")
    moving = {j.find("child").get("link") for j in root.iter("joint")
              if j.get("type") != "fixed" and j.find("child") is not None}
    if base_link is not None:
        moving.add(base_link)  # the free joint
    radius = repair_radius_m
    repaired = []
    for link in root.iter("link"):
        inertial = link.find("inertial")
        problem = _inertia_problem(inertial)
        if problem is None:
            continue
        if link.get("name") not in moving and (problem.startswith("no <inertial>") or problem.startswith("mass")):
            continue  # a massless link fixed to its parent is fine
        if inertial is None:
            inertial = ET.SubElement(link, "inertial")
        mass_el = inertial.find("mass")
        try:
            mass = float(mass_el.get("value")) if mass_el is not None else 0.0
        except (TypeError, ValueError):
            mass = 0.0
        mass = mass if mass > 1e-9 else _REPAIR_MASS_KG
        for tag in ("mass", "inertia"):
            for el in inertial.findall(tag):
                inertial.remove(el)
        ET.SubElement(inertial, "mass", value=f"{mass:.9g}")
        i = 0.4 * mass * radius**2
        ET.SubElement(inertial, "inertia", ixx=f"{i:.9g}", iyy=f"{i:.9g}", izz=f"{i:.9g}", ixy="0", ixz="0", iyz="0")
        repaired.append(f"{link.get('name')} ({problem})")
    if repaired:
        notes.append(f"{len(repaired)} link(s) with an invalid mass or inertia got a {radius * 1000:.0f} mm solid "
                     f"sphere's: {_listing(repaired)}")
    compiler = ET.Element("mujoco")
    ET.SubElement(compiler, "compiler", meshdir="", strippath="false", discardvisual="true", fusestatic="false",
                  balanceinertia="true", angle="radian")
    root.insert(0, compiler)
    return ET.tostring(root, encoding="unicode"), notes


def urdf_for_mujoco(robot: Robot) -> str:
    return prepare_urdf(robot)[0]


def model_notes(robot: Robot) -> list[str]:
    """What :func:`prepare_urdf` changed so that MuJoCo accepts the robot's URDF (empty: nothing)."""
    return prepare_urdf(robot)[1]
