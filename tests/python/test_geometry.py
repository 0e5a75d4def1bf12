"""Mesh and Toolpath: arrays in and out, views, files, bad arrays."""

import numpy as np
import pytest

import nde5d
from conftest import EXAMPLES, sheet


def test_a_mesh_from_arrays_is_viewed_not_copied():
    v, t, _ = sheet(1)
    mesh = nde5d.Mesh(v, t)
    assert mesh.vertices.shape == v.shape and mesh.triangles.shape == t.shape
    np.testing.assert_array_equal(mesh.vertices, v)
    np.testing.assert_array_equal(mesh.triangles, t)
    assert mesh.triangles.dtype == np.int32
    # Two reads are views of one buffer, the mesh's own: nothing is copied.
    assert np.shares_memory(mesh.vertices, mesh.vertices)
    assert not mesh.vertices.flags.writeable and not mesh.triangles.flags.writeable
    with pytest.raises(ValueError):
        mesh.vertices[0, 0] = 1.0
    with pytest.raises(AttributeError):  # a mesh does not change: a view never dangles
        mesh.vertices = v * 2
    held = mesh.vertices
    del mesh
    np.testing.assert_array_equal(held, v)  # the view keeps the mesh alive


@pytest.mark.parametrize("vertices, triangles, says", [
    (np.zeros((3, 2)), [[0, 1, 2]], "vertices: expected an N x 3 array"),
    ([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]], [[0, 1, 2]], "vertices[2] is not finite"),
    (np.eye(3), [[0, 1, 3]], "triangles[0] indexes vertex 3"),
    (np.eye(3), [[0, 1, -1]], "triangles[0] indexes vertex -1"),
    (np.eye(3), [[0.0, 1.0, 2.0]], "triangles: expected integer indices"),
    (np.array([["a", "b", "c"]]), [[0, 0, 0]], "vertices: expected numbers"),
])
def test_bad_mesh_arrays_raise_input_errors_naming_the_array(vertices, triangles, says):
    with pytest.raises(nde5d.InputError, match=says.replace("[", r"\[").replace("]", r"\]")):
        nde5d.Mesh(np.asarray(vertices), np.asarray(triangles))


def test_read_mesh_scales_units_and_writes_back(tmp_path):
    m = nde5d.read_mesh(EXAMPLES / "panel" / "panel.ply")
    mm = nde5d.read_mesh(EXAMPLES / "panel" / "panel.ply", units="mm")
    np.testing.assert_allclose(mm.vertices, m.vertices / 1000)
    assert m.vertex_normals.shape == m.vertices.shape
    nde5d.write_mesh(m, tmp_path / "copy.ply")
    again = nde5d.read_mesh(tmp_path / "copy.ply")
    np.testing.assert_array_equal(again.triangles, m.triangles)
    np.testing.assert_allclose(again.vertices, m.vertices)


def test_a_mesh_goes_to_open3d_and_back():
    o3d = pytest.importorskip("open3d")
    v, t, _ = sheet(2)
    mesh = nde5d.Mesh(v, t)
    tm = mesh.to_open3d()
    assert isinstance(tm, o3d.geometry.TriangleMesh)
    np.testing.assert_array_equal(np.asarray(tm.triangles), t)
    back = nde5d.Mesh.from_open3d(tm)
    np.testing.assert_array_equal(back.vertices, v)


def random_path(n, seed=0):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0] *= -1
    return dict(positions=rng.uniform(-1, 1, (n, 3)), quaternions=q,
                normals=np.tile([0.0, 0.0, 1.0], (n, 1)), kinds=rng.integers(0, 5, n),
                segments=rng.integers(0, 3, n), rows=rng.integers(0, 50, n))


def test_a_toolpath_from_arrays_reads_back_as_given(tmp_path):
    a = random_path(500)
    path = nde5d.Toolpath(**a)
    assert len(path) == 500
    np.testing.assert_array_equal(path.positions, a["positions"])
    q = path.quaternions
    q[q[:, 0] < 0] *= -1
    np.testing.assert_allclose(q, a["quaternions"], atol=1e-12)
    np.testing.assert_array_equal(path.kinds, a["kinds"])
    np.testing.assert_array_equal(path.segments, a["segments"])
    np.testing.assert_array_equal(path.rows, a["rows"])
    np.testing.assert_array_equal(path.cols, np.arange(500))
    np.testing.assert_array_equal(path.faces, -1)
    assert not path.positions.flags.writeable
    for ext in ("npy", "csv", "json"):
        path.write(tmp_path / f"toolpath.{ext}")
    again = nde5d.read_toolpath(tmp_path / "toolpath.npy")
    np.testing.assert_array_equal(again.positions, path.positions)
    from_csv = nde5d.read_toolpath(tmp_path / "toolpath.csv")
    np.testing.assert_allclose(from_csv.positions, path.positions, atol=1e-9)
    record = path.to_numpy()
    np.testing.assert_array_equal(record, np.load(tmp_path / "toolpath.npy"))
    assert record.dtype == nde5d._NPY_DTYPE
    assert [nde5d.KINDS[k] for k in path.kinds[:3]] == \
        [nde5d.KINDS[k] for k in a["kinds"][:3]]


def test_kinds_may_be_given_by_name():
    a = random_path(3)
    a["kinds"] = np.array(["home", "surface", "retract"])
    assert nde5d.Toolpath(**a).kinds.tolist() == [4, 0, 2]


@pytest.mark.parametrize("change, says", [
    (dict(positions=np.zeros((4, 2))), "positions: expected an N x 3 array"),
    (dict(quaternions=np.zeros((4, 3))), "quaternions: expected shape"),
    (dict(quaternions=np.tile([2.0, 0, 0, 0], (4, 1))), "quaternion is not unit length"),
    (dict(positions=np.full((4, 3), np.inf)), "not finite"),
    (dict(kinds=[0, 1, 9, 0]), "kinds: expected codes 0 to 4"),
    (dict(kinds=["surface", "fly", "home", "home"]), "kinds: expected codes 0 to 4"),
    (dict(rows=[0.5, 1, 2, 3]), "rows: expected 32-bit integers"),
    (dict(positions=[["a", "b", "c"]] * 4), "positions: expected numbers"),
    (dict(u=["x", 1, 2, 3]), "u: expected numbers"),
])
def test_bad_toolpath_arrays_raise_input_errors(change, says):
    a = random_path(4)
    a.update(change)
    with pytest.raises(nde5d.InputError, match=says):
        nde5d.Toolpath(**a)


def test_a_large_toolpath_crosses_without_a_python_loop():
    # 10^5 waypoints: the views are the path's own memory, the quaternions
    # one C++ loop (bench/python_arrays.py times 10^6 against numpy).
    path = nde5d.Toolpath(**random_path(100_000))
    positions = path.positions
    assert positions.base is not None and positions.strides[0] > 3 * 8
    assert path.rows.strides[0] == positions.strides[0]
    assert path.quaternions.shape == (100_000, 4)


def test_the_type_stubs_declare_every_public_name():
    import ast
    import pathlib
    stubs_file = pathlib.Path(nde5d.__file__).with_name("__init__.pyi")  # the type stubs
    tree = ast.parse(stubs_file.read_text())
    declared = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    declared |= {t.id for n in tree.body if isinstance(n, (ast.AnnAssign, ast.Assign))
                 for t in ([n.target] if isinstance(n, ast.AnnAssign) else n.targets)
                 if isinstance(t, ast.Name)}
    assert set(nde5d.__all__) <= declared, set(nde5d.__all__) - declared
