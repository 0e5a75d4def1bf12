"""Every stage, called from Python on seeded families with default options."""

import numpy as np
import pytest

import nde5d
from conftest import EXAMPLES, load_job, sheet, top_down

SEEDS = range(4)


@pytest.mark.parametrize("seed", SEEDS)
def test_plan_link_check_on_a_family_of_sheets_with_defaults(seed):
    v, t, size = sheet(seed)
    mesh = nde5d.Mesh(v, t)
    path = nde5d.plan(mesh, top_down(size))
    assert len(path) > 100 and (path.kinds == 0).all()
    assert path.report["coverage"]["fraction"] > 0.9
    # The probe looks down at the sheet: tool z (the quaternion's third
    # column) against the outward normal.
    w, x, y, z = path.quaternions.T
    tool_z = np.column_stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    assert np.allclose(np.einsum("ij,ij->i", tool_z, path.normals), -1, atol=1e-6)
    ordered = nde5d.order(path)
    assert sorted(map(tuple, ordered.positions)) == sorted(map(tuple, path.positions))
    steps = []
    linked = nde5d.link(ordered, mesh, progress=lambda step, done, total: steps.append(step))
    assert {nde5d.KINDS[k] for k in linked.kinds} >= {"surface", "approach", "retract"}
    certificate = nde5d.check(linked, mesh, progress=lambda step, *_: steps.append(step))
    assert {"cell", "link", "check"} <= set(steps)
    assert certificate.ok, certificate.violations[:5]
    assert certificate.report["waypoints"] == len(linked)


def test_the_gantry_plan_needs_no_mesh():
    path = nde5d.plan(None, approaches=[{"mode": "gantry", "origin": [0, 0, 0.3],
                                         "look_at": [0, 0, 0], "up": [0, 1, 0],
                                         "size": [0.1, 0.1], "step": ["10 mm", "10 mm"]}])
    assert len(path) == 121


def test_options_as_a_dict_and_as_keywords_are_one_decode():
    v, t, size = sheet(5)
    mesh = nde5d.Mesh(v, t)
    a = nde5d.plan(mesh, dict(top_down(size), standoff="5 mm"))
    b = nde5d.plan(mesh, top_down(size), standoff=0.005)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert a.standoff == b.standoff == pytest.approx(0.005)


def test_progress_is_reported_and_a_raising_callback_stops_the_stage():
    v, t, size = sheet(6)
    mesh = nde5d.Mesh(v, t)
    steps = []
    nde5d.plan(mesh, top_down(size), progress=lambda step, done, total: steps.append(step))
    assert {"bvh", "raycast"} <= set(steps)

    def stop(step, done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        nde5d.plan(mesh, top_down(size), progress=stop)


def test_solve_and_post_on_the_cell_example():
    job = load_job("cell")
    mesh = nde5d.read_mesh(EXAMPLES / "panel" / "panel.ply")
    path = nde5d.link(nde5d.plan(mesh, job["plan"]), mesh, job["motion"],
                      obstacles=[EXAMPLES / "cell" / "table.ply"])
    solution = nde5d.solve(path, job["robot"])
    assert solution.joints.shape == (len(path), 6)
    assert solution.reachable.all() and np.isfinite(solution.joints).all()
    assert solution.scan_time > 0
    files = nde5d.post(path, job["robot"], job["post"], joints=solution)
    assert list(files) == ["PANEL_UT.LS"] and files["PANEL_UT.LS"].startswith("/PROG")
    arm = nde5d.check(path, mesh, job["motion"], obstacles=[EXAMPLES / "cell" / "table.ply"],
                      robot=job["robot"], post=job["post"], joints=solution)
    assert arm.report["commanded_motion"]
    # One cell for both: the same path and certificate as with the meshes.
    cell = nde5d.Cell(mesh, [EXAMPLES / "cell" / "table.ply"])
    assert cell.bodies == ["part", "table.ply"]
    planned = nde5d.plan(cell, job["plan"])  # on the cell's scene: the same path
    np.testing.assert_array_equal(planned.to_numpy(), nde5d.plan(mesh, job["plan"]).to_numpy())
    assert planned.report["coverage"] == nde5d.plan(mesh, job["plan"]).report["coverage"]
    again = nde5d.link(planned, cell, job["motion"])
    np.testing.assert_array_equal(again.to_numpy(), path.to_numpy())
    assert nde5d.check(again, cell, job["motion"], robot=job["robot"], post=job["post"],
                       joints=solution).json == arm.json
    with pytest.raises(nde5d.OptionError, match="obstacles"):
        nde5d.link(path, cell, obstacles=[mesh])
    unreachable = nde5d.solve(path, job["robot"], base={"xyz": [-5, 0, 0]})
    assert not unreachable.reachable.any() and np.isnan(unreachable.joints).all()
    with pytest.raises(nde5d.InputError, match="unreachable|reach"):
        nde5d.post(path, dict(job["robot"], base={"xyz": [-5, 0, 0]}), job["post"])


def test_reconstruct_from_the_capture_folder_and_from_arrays_agree(tmp_path, cli):
    capture = EXAMPLES / "vice" / "capture"
    folder = nde5d.reconstruct(capture=capture)
    assert len(folder.mesh.triangles) > 1000 and len(folder.points) > 1000
    code, err = cli("reconstruct", "--capture", capture, "--out", tmp_path / "cli")
    assert code == 0, err
    nde5d.write_mesh(folder.mesh, tmp_path / "mesh.ply")  # the CLI's mesh, byte for byte
    assert (tmp_path / "mesh.ply").read_bytes() == (tmp_path / "cli" / "mesh.ply").read_bytes()
    import yaml
    with open(capture / "capture.yaml", encoding="utf-8") as f:
        spec = yaml.safe_load(f)
    depth = [nde5d.read_depth(capture / fr["depth"], spec.get("depth_scale", 1000))
             for fr in spec["frames"]]
    poses = [np.asarray(fr["T_world_camera"], dtype=float).reshape(4, 4)
             if isinstance(fr.get("T_world_camera"), list) else fr["T_world_camera"]
             for fr in spec["frames"]]
    assert all(isinstance(p, np.ndarray) for p in poses), "capture.yaml's poses as matrices"
    intrinsics = spec["intrinsics"]
    arrays = nde5d.reconstruct(depth=depth, intrinsics=intrinsics, poses=poses,
                               depth_scale=spec.get("depth_scale", 1000))
    np.testing.assert_allclose(arrays.points, folder.points)
    np.testing.assert_array_equal(arrays.mesh.triangles, folder.mesh.triangles)
    assert len(folder.colors) == 0
    # Colour frames registered to the depth frames colour the cloud.
    orange = [np.full((d.shape[0], d.shape[1], 3), (255, 128, 0), np.uint8) for d in depth]
    coloured = nde5d.reconstruct(depth=depth, intrinsics=intrinsics, poses=poses,
                                 colors=orange, depth_scale=spec.get("depth_scale", 1000))
    assert coloured.colors.shape == coloured.points.shape
    np.testing.assert_allclose(coloured.colors.mean(axis=0), [1.0, 128 / 255, 0.0], atol=0.01)


def test_run_takes_a_path_yaml_text_or_a_dict(tmp_path, monkeypatch):
    monkeypatch.chdir(EXAMPLES / "panel")
    report = nde5d.run(EXAMPLES / "panel" / "job.yaml", tmp_path / "a")
    text = (EXAMPLES / "panel" / "job.yaml").read_text()
    from_text = nde5d.run(text, tmp_path / "b")
    from_dict = nde5d.run(load_job("panel"), tmp_path / "c")
    assert report["waypoints"] == from_text["waypoints"] == from_dict["waypoints"] > 0
    a, b = (np.load(tmp_path / d / "toolpath.npy") for d in "ab")
    np.testing.assert_array_equal(a, b)
    drawn = nde5d.view(tmp_path / "a", max_triangles=1000)
    assert drawn["layers"] and (tmp_path / "a" / "scene.html").stat().st_size > 100_000


def test_options_are_the_job_files():
    table = nde5d.options()
    assert {"plan", "order", "motion", "robot", "post", "reconstruct"} <= set(table)
    standoff = next(r for r in nde5d.options("plan") if r["key"] == "plan.standoff")
    assert standoff["kind"].startswith("length") and standoff["help"]
    with pytest.raises(nde5d.OptionError, match="no such job section"):
        nde5d.options("lunch")


def test_a_stage_releases_the_gil_while_it_runs():
    import threading
    v, t, size = sheet(7, n=120)
    mesh = nde5d.Mesh(v, t)
    options = top_down(size, step="1 mm")
    done = threading.Event()
    result = {}

    def work():
        result["path"] = nde5d.plan(mesh, options)
        done.set()

    worker = threading.Thread(target=work)
    ticks = 0
    worker.start()
    while not done.is_set():  # runs only while the plan does not hold the GIL
        ticks += 1
    worker.join()
    assert len(result["path"]) > 10_000
    assert ticks > 1000, "the main thread did not run while the stage did"


def test_an_empty_toolpath_and_an_empty_mesh():
    empty = nde5d.Toolpath(np.zeros((0, 3)), np.zeros((0, 4)))
    assert len(empty) == 0 and empty.positions.shape == (0, 3) and empty.kinds.shape == (0,)
    assert empty.quaternions.shape == (0, 4)
    mesh = nde5d.Mesh(np.zeros((0, 3)), np.zeros((0, 3), int))
    with pytest.raises(nde5d.InputError):
        nde5d.plan(mesh, top_down((0.1, 0.1)))


def test_simulate_and_fuse_write_what_the_cli_writes(tmp_path, monkeypatch, cli):
    job = load_job("scan")
    monkeypatch.chdir(EXAMPLES / "scan")  # the job's relative paths, as from its folder
    mesh = nde5d.read_mesh(job["mesh"]["path"])
    nde5d.plan(mesh, job["plan"]).write(tmp_path / "toolpath.npy")
    path = str(tmp_path / "toolpath.npy")
    report = nde5d.simulate(tmp_path / "sim", mesh=job["mesh"], toolpath=path,
                            simulate=job["simulate"], robot=job["robot"])
    assert report["simulate"]["defects"] == 3
    fuse = dict(job["fuse"], poses=str(tmp_path / "sim" / "poses.csv"),
                readings=str(tmp_path / "sim" / "readings.csv"))
    image = nde5d.fuse(tmp_path / "image", mesh=job["mesh"], toolpath=path, fuse=fuse)
    assert image["nde"]["imaged"] > 1000
    code, err = cli("simulate", "--job", "job.yaml", "--toolpath", path, "--out", tmp_path / "cli")
    assert code == 0, err
    for name in ("poses.csv", "readings.csv", "truth.json"):
        assert (tmp_path / "sim" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    code, err = cli("fuse", "--job", "job.yaml", "--toolpath", path, "--poses",
                    tmp_path / "cli" / "poses.csv", "--readings", tmp_path / "cli" / "readings.csv",
                    "--out", tmp_path / "cli-image")
    assert code == 0, err
    assert (tmp_path / "image" / "nde_points.ply").read_bytes() == \
        (tmp_path / "cli-image" / "nde_points.ply").read_bytes()
