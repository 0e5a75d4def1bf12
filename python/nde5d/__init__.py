"""nde5d: robotic 5-axis nondestructive evaluation, from Python.

Every stage of the `nde5d` command on numpy arrays: read or build a Mesh,
plan a Toolpath over it, order it, link it into a safe path, certify it,
solve it for a robot, post its program, reconstruct a part from depth
frames, and run whole jobs. Options are the job file's keys (docs/job-file.md)
given as a dict or as keyword arguments, in SI units or as strings with
units ("5 mm"); a bad one raises OptionError (a ValueError) naming the dotted
field. docs/python.md has a worked example.
"""

import io as _io
import json as _json
import os as _os
import tempfile as _tempfile

import numpy as _np

# Open3D's OpenMP threads would spin at every barrier, starving nde5d's TBB
# threads; libgomp reads the policy when the extension loads it (the CLI
# sets the same default, src/recon/openmp_wait_policy.cpp).
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from . import _nde5d  # noqa: E402
from ._nde5d import FileError, InputError, Mesh, OptionError, __version__
from ._options import _option_error
from ._options import length_text as _length_text
from ._options import section_json as _section_json
from ._options import to_json as _to_json

__all__ = [
    "Cell", "Certificate", "check", "FileError", "fuse", "InputError", "KINDS", "link", "Mesh",
    "OptionError", "options", "order", "plan", "post", "read_depth", "read_mesh", "read_toolpath",
    "reconstruct", "Reconstruction", "run", "simulate", "Solution", "solve", "Toolpath", "view",
    "write_mesh", "__version__",
]

# The message names the file already; OSError's own str would print
# "[Errno None] None: 'file'" once filename is set.
FileError.__str__ = lambda self: str(self.args[0]) if self.args else ""

#: What each waypoint is for, by its `kinds` code (only surface waypoints record data).
KINDS = ("surface", "approach", "retract", "transit", "home")

# toolpath.npy's record (docs/formats.md): 113 bytes a waypoint.
_NPY_DTYPE = _np.dtype([(name, "<f8") for name in
                        ("x", "y", "z", "qw", "qx", "qy", "qz", "nx", "ny", "nz", "u", "v")] +
                       [("kind", "u1")] +
                       [(name, "<i4") for name in ("segment", "row", "col", "face")])


# ---- meshes -------------------------------------------------------------------

def read_mesh(path, units="m"):
    """Reads a PLY, STL, OBJ or OFF mesh as `nde5d plan` does (welded,
    degenerate faces removed, faces oriented), scaled from `units` to metres."""
    return _nde5d._read_mesh(_os.fspath(path), units)


def write_mesh(mesh, path):
    """Writes the mesh as the CLI writes mesh.ply: binary PLY, metres, float32
    coordinates."""
    _nde5d._write_mesh(mesh, _os.fspath(path))


def _mesh_to_open3d(self):
    """This mesh as an open3d.geometry.TriangleMesh (needs Open3D's Python package)."""
    import open3d  # optional: only this method needs it

    # Open3D copies into its own vectors, from arrays it may write.
    out = open3d.geometry.TriangleMesh(open3d.utility.Vector3dVector(_np.array(self.vertices)),
                                       open3d.utility.Vector3iVector(_np.array(self.triangles)))
    if len(self.vertex_normals):
        out.vertex_normals = open3d.utility.Vector3dVector(_np.array(self.vertex_normals))
    return out


def _mesh_from_open3d(mesh):
    """A Mesh of an open3d.geometry.TriangleMesh's vertices and triangles."""
    return Mesh(_np.asarray(mesh.vertices), _np.asarray(mesh.triangles))


Mesh.to_open3d = _mesh_to_open3d
Mesh.from_open3d = staticmethod(_mesh_from_open3d)


# ---- toolpaths ----------------------------------------------------------------

def _floats(name, value):
    """An array of float64, or InputError naming it."""
    try:
        return _np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected numbers") from None


class Toolpath:
    """An ordered list of waypoints: tool poses the robot visits, in metres.

    The arrays are read-only: `positions` (N x 3, the TCP), `normals` (N x 3,
    the outward surface normal), `kinds` (N, int32 codes into KINDS),
    `segments`, `rows`, `cols`, `faces` (N, int32) and `u`, `v` (N, metres)
    are views of the path's memory; `quaternions` (N x 4, w first: the tool
    frame, +z into the surface) is computed on each access. `report` is the
    report.json fields of the stage that made the path.
    """

    def __init__(self, positions, quaternions, normals=None, kinds=None, segments=None,
                 rows=None, cols=None, u=None, v=None, faces=None):
        positions = _floats("positions", positions)
        if positions.ndim != 2 or positions.shape[1] != 3:
            raise InputError(f"positions: expected an N x 3 array, got shape {positions.shape}")
        n = len(positions)
        record = _np.zeros(n, dtype=_NPY_DTYPE)
        record["face"] = -1
        record["col"] = _np.arange(n)

        def column(name, value, width):
            a = _np.asarray(value)
            if a.shape != ((n, width) if width > 1 else (n,)):
                raise InputError(f"{name}: expected shape {(n, width) if width > 1 else (n,)}, "
                                 f"got {a.shape}")
            return a

        for i, f in enumerate("xyz"):
            record[f] = positions[:, i]
        q = _floats("quaternions", column("quaternions", quaternions, 4))
        for i, f in enumerate(("qw", "qx", "qy", "qz")):
            record[f] = q[:, i]
        if normals is not None:
            nrm = _floats("normals", column("normals", normals, 3))
            for i, f in enumerate(("nx", "ny", "nz")):
                record[f] = nrm[:, i]
        if kinds is not None:
            k = column("kinds", kinds, 1)
            if k.dtype.kind in "US":
                k = _np.array([KINDS.index(x) if x in KINDS else 255 for x in k.tolist()])
            if k.dtype.kind not in "iu" or (n and (k.min() < 0 or k.max() >= len(KINDS))):
                raise InputError(f"kinds: expected codes 0 to {len(KINDS) - 1} or names {KINDS}")
            record["kind"] = k
        for name, value in (("segment", segments), ("row", rows), ("col", cols), ("face", faces)):
            if value is not None:
                a = column(name + "s", value, 1)
                if a.dtype.kind not in "iu" or (n and (a.min() < -2**31 or a.max() >= 2**31)):
                    raise InputError(f"{name}s: expected 32-bit integers")
                record[name] = a
        for name, value in (("u", u), ("v", v)):
            if value is not None:
                record[name] = _floats(name, column(name, value, 1))
        buffer = _io.BytesIO()
        _np.save(buffer, record)
        self._c = _nde5d._Toolpath.from_npy(buffer.getvalue(), "Toolpath arrays")
        self.report = {}
        self.standoff = None

    @classmethod
    def _wrap(cls, c, report=None, standoff=None):
        path = cls.__new__(cls)
        path._c = c
        path.report = report or {}
        path.standoff = standoff
        return path

    @classmethod
    def read(cls, path):
        """Reads a toolpath.npy or toolpath.csv (by its extension)."""
        return cls._wrap(_nde5d._Toolpath.read(_os.fspath(path)))

    def write(self, path):
        """Writes toolpath.npy, .csv or .json (by the extension), as the CLI does."""
        ext = _os.path.splitext(_os.fspath(path))[1].lstrip(".").lower()
        data = self._c.encode(ext)
        with open(path, "wb") as f:
            f.write(data)

    def to_numpy(self):
        """The whole path as toolpath.npy's structured array (one record a waypoint)."""
        return _np.load(_io.BytesIO(self._c.encode("npy")))

    def __len__(self):
        return len(self._c)

    def __repr__(self):
        counts = _np.bincount(self.kinds, minlength=len(KINDS)) if len(self) else [0] * len(KINDS)
        parts = ", ".join(f"{c} {k}" for k, c in zip(KINDS, counts) if c)
        return f"nde5d.Toolpath({len(self)} waypoints{': ' + parts if parts else ''})"

    positions = property(lambda self: self._c.positions)
    quaternions = property(lambda self: self._c.quaternions)
    normals = property(lambda self: self._c.normals)

    def _member(self, name, dtype):
        members = self._c._members
        return members[name] if members else _np.zeros(0, dtype)

    kinds = property(lambda self: self._member("kinds", _np.int32))
    segments = property(lambda self: self._member("segments", _np.int32))
    rows = property(lambda self: self._member("rows", _np.int32))
    cols = property(lambda self: self._member("cols", _np.int32))
    faces = property(lambda self: self._member("faces", _np.int32))
    u = property(lambda self: self._member("u", float))
    v = property(lambda self: self._member("v", float))


def read_toolpath(path):
    """Reads a toolpath.npy or toolpath.csv (by its extension)."""
    return Toolpath.read(path)


# ---- the stages -----------------------------------------------------------------

def plan(mesh, options=None, /, *, progress=None, **keys):
    """`nde5d plan`: the `plan:` section's options over `mesh` (a Cell: its
    part, on the scene it built; None: gantry approaches only). Returns the
    rows in plan.order, not organized, linked or certified (see order, link,
    check); `report` has the counts and the coverage."""
    text = _section_json("plan", options, keys)
    if isinstance(mesh, Cell):  # its scene is the planner's too
        c, report, standoff = _nde5d._plan_cell(mesh._c, text, progress)
    else:
        c, report, standoff = _nde5d._plan(mesh, text, progress)
    return Toolpath._wrap(c, _json.loads(report), standoff)


def order(toolpath, options=None, /, *, progress=None, **keys):
    """`nde5d order`: the `order:` section's organizer (the same waypoints,
    reordered); `report` has every candidate's cost."""
    c, report = _nde5d._order(toolpath._c, _section_json("order", options, keys), progress)
    return Toolpath._wrap(c, _json.loads(report), toolpath.standoff)


def _obstacles(obstacles):
    """(name, Mesh) pairs from meshes, (name, mesh) pairs or mesh files."""
    out = []
    for i, o in enumerate(obstacles):
        if isinstance(o, Mesh):
            out.append((f"obstacle_{i}", o))
        elif isinstance(o, tuple):
            out.append((str(o[0]), o[1] if isinstance(o[1], Mesh) else read_mesh(o[1])))
        else:
            out.append((_os.path.basename(_os.fspath(o)), read_mesh(o)))
    return out


class Cell:
    """The part and the obstacles (meshes, (name, mesh) pairs or mesh files)
    with their BVHs and indices, built once: give it to plan, link and check
    in place of the mesh, so a large part's scene is built once for all
    three, as the CLI's plan does. `bodies` names them ("part" first)."""

    def __init__(self, mesh, obstacles=(), *, progress=None):
        self._c = _nde5d._Cell(mesh, _obstacles(obstacles), progress)
        self.mesh = mesh

    @property
    def bodies(self):
        return self._c.bodies

    def __repr__(self):
        return f"nde5d.Cell({', '.join(self.bodies)})"


def _cell(mesh, obstacles, progress):
    """The Cell given, or one of the mesh and the obstacles."""
    if isinstance(mesh, Cell):
        if obstacles:
            raise _option_error("obstacles", "are the Cell's: build the Cell with them")
        return mesh._c
    return _nde5d._Cell(mesh, _obstacles(obstacles), progress)


def _standoff(toolpath, standoff):
    """plan.standoff: given, else the plan's that made the path, else 0."""
    if standoff is None:
        standoff = toolpath.standoff if toolpath.standoff is not None else 0.0
    return _length_text(standoff, "plan.standoff")


def link(toolpath, mesh, options=None, /, *, obstacles=(), standoff=None, progress=None,
         **keys):
    """The `motion:` section's linker: home, lead, retract and transit moves that
    keep the probe clear of the part and the obstacles (meshes, (name, mesh)
    pairs, or mesh files), or of a Cell given for `mesh`. `standoff` is
    plan.standoff (default: the plan's)."""
    c, report = _nde5d._link(toolpath._c, _cell(mesh, obstacles, progress),
                             _section_json("motion", options, keys), _standoff(toolpath, standoff),
                             progress)
    return Toolpath._wrap(c, _json.loads(report), toolpath.standoff)


class Certificate:
    """A toolpath's certificate: `ok`, `report` (certificate.json without its
    violations), `violations` (a structured array, one record each) and
    `json` (certificate.json's text, byte for byte the CLI's)."""

    _DTYPE = [("waypoint", "<i8"), ("segment", "<i4"), ("row", "<i4"), ("kind", "U24"),
              ("is_move", "?"), ("distance_m", "<f8"), ("where", "<f8", (3,)),
              ("against", "O"), ("link", "O")]

    def __init__(self, text, columns):
        self.json = text
        self.report = _json.loads(text)
        self.report.pop("violations", None)
        n = len(columns["waypoint"])
        self.violations = _np.empty(n, dtype=self._DTYPE)
        for name in columns:
            self.violations[name] = columns[name]
        self.report["violation_count"] = n
        self.ok = n == 0

    def write(self, path):
        """Writes certificate.json."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.json)

    def __repr__(self):
        return f"nde5d.Certificate({'ok' if self.ok else f'{len(self.violations)} violations'})"


def check(toolpath, mesh, options=None, /, *, obstacles=(), standoff=None, robot=None,
          post=None, joints=None, progress=None, **keys):
    """`nde5d check`: certifies the path against the part and the obstacles with
    the `motion:` section's probe and rules. With `robot` (the `robot:`
    section), the motion its program commands is certified, the arm included
    (`post`: the `post:` section; `joints`: an N x 6 solution, else solved)."""
    robot_json = None if robot is None else _section_json("robot", robot, {})
    post_json = None if post is None else _section_json("post", post, {})
    if isinstance(joints, Solution):
        joints = joints.joints
    text, columns = _nde5d._check(toolpath._c, _cell(mesh, obstacles, progress),
                                  _section_json("motion", options, keys),
                                  _standoff(toolpath, standoff), robot_json, post_json,
                                  None if joints is None else _np.asarray(joints, dtype=float),
                                  progress)
    return Certificate(text, columns)


class Solution:
    """A path's joint solution: `joints` (N x 6 radians, the model's
    convention; NaN rows where unreachable), `reachable` (N booleans), `report`
    (solve.json), `scan_time` (seconds) and `joints_csv` (joints.csv's text)."""

    def __init__(self, joints, reachable, solve_json, joints_csv):
        self.joints = joints
        self.reachable = reachable
        self.report = _json.loads(solve_json)
        self.json = solve_json
        self.joints_csv = joints_csv
        self.scan_time = self.report["time"]["total_s"]

    def __repr__(self):
        return (f"nde5d.Solution({int(self.reachable.sum())} of {len(self.reachable)} reachable, "
                f"scan {self.scan_time:.1f} s)")


def solve(toolpath, options=None, /, *, progress=None, **keys):
    """`nde5d solve`: the `robot:` section (model, base, tool, ...) solved along
    the path, one configuration per segment, and the scan time."""
    return Solution(*_nde5d._solve(toolpath._c, _section_json("robot", options, keys), progress))


def post(toolpath, robot, options=None, /, *, joints=None, progress=None, **keys):
    """`nde5d post`: the robot program (the `post:` section) of the path solved
    for `robot` (the `robot:` section), or of `joints`. Returns {file name: text}."""
    if isinstance(joints, Solution):
        joints = joints.joints
    files = _nde5d._post(toolpath._c, _section_json("robot", robot, {}),
                         _section_json("post", options, keys),
                         None if joints is None else _np.asarray(joints, dtype=float), progress)
    return {name: data.decode("utf-8") for name, data in files.items()}


class Reconstruction:
    """A reconstructed part: `mesh`, the cleaned cloud (`points`, `normals`,
    `colors`: N x 3 arrays, colours in [0, 1] or empty) and `report`."""

    def __init__(self, mesh, points, normals, colors, report):
        self.mesh, self.points, self.normals, self.colors = mesh, points, normals, colors
        self.report = _json.loads(report)

    def __repr__(self):
        return f"nde5d.Reconstruction({self.mesh!r}, {len(self.points)} points)"


def read_depth(path, depth_scale=1000.0):
    """A 16-bit depth PNG or TIFF as an H x W uint16 array of raw units
    (`depth_scale` a metre), as a capture folder's frames are read."""
    return _nde5d._read_depth(_os.fspath(path), float(depth_scale))


def reconstruct(options=None, /, *, depth=None, intrinsics=None, poses=None, colors=None,
                depth_scale=1000.0, progress=None, **keys):
    """`nde5d reconstruct`: the `reconstruct:` section, from its `capture` folder
    or from frames in memory: `depth` (H x W uint16 arrays, `depth_scale` raw
    units a metre), `intrinsics` ({width, height, fx, fy, cx, cy}), `poses`
    (4 x 4 T_world_camera arrays, one a frame, None where unknown) and, if
    given, `colors` (H x W x 3 uint8 RGB registered to each depth frame)."""
    section = dict(options or {}, **keys)
    if depth is None:
        return Reconstruction(*_nde5d._reconstruct(_to_json("reconstruct", section), progress))
    if "capture" in section:
        raise _option_error("reconstruct.capture", "give a capture folder or depth frames, not both")
    if intrinsics is None or poses is None or len(poses) != len(depth):
        raise InputError("reconstruct: depth frames need intrinsics and one pose (or None) each")
    if colors is not None and len(colors) != len(depth):
        raise InputError("reconstruct: colors need one frame a depth frame")
    with _tempfile.TemporaryDirectory(prefix="nde5d-capture-") as folder:
        frames = []
        for i, (d, pose) in enumerate(zip(depth, poses)):
            name = f"depth_{i:04d}.png"
            _nde5d._write_depth_png(_np.ascontiguousarray(d), float(depth_scale),
                                    _os.path.join(folder, name))
            frame = {"depth": name}
            if colors is not None:
                frame["color"] = f"color_{i:04d}.png"
                _nde5d._write_color_png(_np.ascontiguousarray(colors[i]),
                                        _os.path.join(folder, frame["color"]))
            if pose is not None:
                frame["T_world_camera"] = _np.asarray(pose, dtype=float).reshape(16).tolist()
            frames.append(frame)
        capture = {"intrinsics": dict(intrinsics), "depth_scale": float(depth_scale),
                   "frames": frames}
        with open(_os.path.join(folder, "capture.yaml"), "w", encoding="utf-8") as f:
            f.write(_to_json("", capture))
        section["capture"] = folder
        return Reconstruction(*_nde5d._reconstruct(_to_json("reconstruct", section), progress))


# ---- whole jobs and the file-based stages ----------------------------------------

def _sections(job):
    """A job (a dict of sections, or YAML text) as the JSON the loaders read."""
    if isinstance(job, str):
        return job
    return _to_json("", job)


def run(job, out, *, from_stage=None, progress=None):
    """`nde5d run`: every stage the job has a section for, into the folder `out`
    (all its files or none). `job` is a job file's path, YAML text, or a dict of
    sections (relative paths against the working folder). Returns report.json."""
    if isinstance(job, _os.PathLike) or (isinstance(job, str) and "\n" not in job and (
            _os.path.isfile(job) or job.endswith((".yaml", ".yml")))):
        report = _nde5d._run(_os.fspath(job), "", _os.fspath(out), from_stage, progress)
    else:
        report = _nde5d._run(None, _sections(job), _os.fspath(out), from_stage, progress)
    return _json.loads(report)


def view(folder, *, max_triangles=3_000_000, max_points=2_000_000):
    """`nde5d view`: an output folder drawn into folder/scene.html (docs/viewer.md).
    Returns {"layers": {layer: count}, "warnings": [...]}."""
    layers, warnings = _nde5d._view(_os.fspath(folder), int(max_triangles), int(max_points))
    return {"layers": dict(layers), "warnings": list(warnings)}


def options(section=None):
    """`nde5d options`: every job-file option, section by section, as
    {section: [{key, kind, default, range, help}, ...]} (one section's list
    when `section` is given)."""
    table = _nde5d._options()
    if section is None:
        return table
    if section not in table:
        raise _option_error(section, "no such job section")
    return table[section]


def fuse(out, *, progress=None, **sections):
    """`nde5d fuse`: the scan's logs (`fuse`, `mesh`, and optionally `toolpath`
    and `robot` sections) into the NDE image files in `out`. Returns report.json."""
    return _json.loads(_nde5d._fuse(_sections(sections), _os.fspath(out), progress))


def simulate(out, *, progress=None, **sections):
    """`nde5d simulate`: the logs of a simulated scan (`mesh`, `toolpath`,
    `simulate`, optionally `robot` sections) into `out`. Returns report.json."""
    return _json.loads(_nde5d._simulate(_sections(sections), _os.fspath(out), progress))
