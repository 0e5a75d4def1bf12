"""Bad input raises the documented exception, naming the field or the file;
nothing crashes the interpreter."""

import numpy as np
import pytest

import nde5d
from conftest import EXAMPLES, sheet, top_down


@pytest.fixture(scope="module")
def mesh():
    v, t, _ = sheet(3)
    return nde5d.Mesh(v, t)


@pytest.fixture(scope="module")
def path(mesh):
    return nde5d.plan(mesh, top_down((0.2, 0.2)))


@pytest.mark.parametrize("keys, field", [
    (dict(bogus=1), "plan.bogus"),
    (dict(standoff="5 parsecs"), "plan.standoff"),
    (dict(standoff=-0.001), "plan.standoff"),
    (dict(standoff=float("nan")), "plan.standoff"),
    (dict(standoff=object()), "plan.standoff"),
    (dict(approaches=[{"origin": [0, 0], "look_at": [0, 0, 0], "size": [1, 1],
                       "step": [0.01, 0.01]}]), "plan.approaches[0].origin"),
    (dict(approaches=[]), "plan.approaches"),
])
def test_a_bad_plan_option_is_an_option_error_naming_its_field(mesh, keys, field):
    options = top_down((0.2, 0.2))
    options.update(keys)
    with pytest.raises(nde5d.OptionError) as e:
        nde5d.plan(mesh, options)
    assert e.value.field == field and str(e.value).startswith(field)
    assert isinstance(e.value, ValueError)


def test_options_that_are_not_a_mapping_are_refused(mesh):
    with pytest.raises(nde5d.OptionError, match="plan: expected a mapping"):
        nde5d.plan(mesh, ["standoff", 1])


@pytest.mark.parametrize("call, field", [
    (lambda p, m: nde5d.order(p, method="teleport"), "order.method"),
    (lambda p, m: nde5d.order(p, weight="time"), "order.weight"),
    (lambda p, m: nde5d.order(p, toolpath="x.npy"), "order.toolpath"),
    (lambda p, m: nde5d.link(p, m, clearance="-1 mm"), "motion.clearance"),
    (lambda p, m: nde5d.link(p, m, standoff="far"), "plan.standoff"),
    (lambda p, m: nde5d.check(p, m, probe={"radius": "big"}), "motion.probe.radius"),
    (lambda p, m: nde5d.solve(p, model="no_such_robot"), "robot.model"),
    (lambda p, m: nde5d.solve(p, model="arcmate100ib", scan_speed=0), "robot.scan_speed"),
    (lambda p, m: nde5d.post(p, {"model": "arcmate100ib"}, format="gcode"), "post.format"),
    (lambda p, m: nde5d.check(p, m, joints=np.zeros((len(p), 6))), "joints"),
    (lambda p, m: nde5d.reconstruct(voxel=1), "reconstruct.capture"),
    (lambda p, m: nde5d.run({"plan": {"standoff": "x"}}, "/tmp/nde5d-never"), "plan.standoff"),
    (lambda p, m: nde5d.run("plan: {approaches: []}\nbogus: 1\n", "/tmp/nde5d-never"), "bogus"),
    (lambda p, m: nde5d.run({"plan": {}}, "/tmp/nde5d-never", from_stage="lunch"), "from_stage"),
])
def test_every_stage_names_the_bad_field(path, mesh, call, field):
    with pytest.raises(nde5d.OptionError) as e:
        call(path, mesh)
    assert e.value.field.startswith(field), str(e.value)


def test_a_missing_file_is_an_os_error_naming_it(tmp_path):
    for call in (lambda f: nde5d.read_mesh(f), lambda f: nde5d.read_toolpath(f),
                 lambda f: nde5d.read_depth(f), lambda f: nde5d.run(f, tmp_path / "out"),
                 lambda f: nde5d.reconstruct(capture=f)):
        missing = tmp_path / "missing.yaml"
        with pytest.raises(OSError) as e:
            call(missing)
        assert isinstance(e.value, nde5d.FileError) and str(missing) in str(e.value)
    assert not (tmp_path / "out").exists()


def test_a_malformed_file_is_a_file_error_naming_it(tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    with pytest.raises(nde5d.FileError) as e:
        nde5d.read_mesh(bad)
    assert e.value.filename == str(bad)
    csv = tmp_path / "toolpath.csv"
    csv.write_text("x,y\n1,2\n")
    with pytest.raises(nde5d.FileError, match="toolpath.csv"):
        nde5d.read_toolpath(csv)
    with pytest.raises(nde5d.FileError, match="job"):
        nde5d.run("plan: [unclosed\n", tmp_path / "out")


def test_bad_depth_frames_are_refused():
    with pytest.raises(nde5d.InputError, match="uint16"):
        nde5d.reconstruct(depth=[np.zeros((4, 4))], intrinsics={}, poses=[None])
    with pytest.raises(nde5d.InputError, match="one pose"):
        nde5d.reconstruct(depth=[np.zeros((4, 4), np.uint16)], intrinsics={}, poses=[])
    with pytest.raises(nde5d.InputError, match="colors: expected H x W x 3"):
        nde5d.reconstruct(depth=[np.zeros((4, 4), np.uint16)], intrinsics={}, poses=[None],
                          colors=[np.zeros((4, 4), np.uint8)])
