"""The bindings give the CLI's results on the shipped examples, byte for
byte: toolpath, certificate, joints, solve.json and the program."""

import pytest

import nde5d
from conftest import EXAMPLES, load_job

CELL = EXAMPLES / "cell"


@pytest.fixture(scope="module")
def cli_outputs(tmp_path_factory):
    import os
    import subprocess
    out = tmp_path_factory.mktemp("cli")
    exe = os.environ.get("NDE5D_CLI", str(EXAMPLES.parent / "build" / "nde5d"))
    job = CELL / "job.yaml"

    def run(*args):
        subprocess.run([exe, *map(str, args)], check=True, capture_output=True)

    run("plan", "--job", job, "--out", out / "plan")
    path = out / "plan" / "toolpath.npy"
    run("solve", "--job", job, "--toolpath", path, "--out", out / "solve")
    run("post", "--job", job, "--toolpath", path, "--out", out / "post")
    run("check", "--job", job, "--toolpath", path, "--out", out / "check")
    run("order", "--job", EXAMPLES / "panel" / "job.yaml", "--set", f"order.toolpath={path}",
        "--out", out / "order")
    return out


def test_plan_and_link_give_the_cli_toolpath_and_certificate(cli_outputs, tmp_path):
    job = load_job("cell")
    mesh = nde5d.read_mesh(EXAMPLES / "panel" / "panel.ply")
    path = nde5d.plan(mesh, job["plan"])
    path = nde5d.link(path, mesh, job["motion"], obstacles=[CELL / "table.ply"])
    path.write(tmp_path / "toolpath.npy")
    assert (tmp_path / "toolpath.npy").read_bytes() == \
        (cli_outputs / "plan" / "toolpath.npy").read_bytes()
    certificate = nde5d.check(path, mesh, job["motion"], obstacles=[CELL / "table.ply"])
    assert certificate.json == (cli_outputs / "plan" / "certificate.json").read_text()


def test_order_gives_the_cli_order(cli_outputs, tmp_path):
    path = nde5d.read_toolpath(cli_outputs / "plan" / "toolpath.npy")
    nde5d.order(path).write(tmp_path / "toolpath.npy")
    assert (tmp_path / "toolpath.npy").read_bytes() == \
        (cli_outputs / "order" / "toolpath.npy").read_bytes()


def test_check_with_the_robot_gives_the_cli_certificate(cli_outputs):
    job = load_job("cell")
    mesh = nde5d.read_mesh(EXAMPLES / "panel" / "panel.ply")
    path = nde5d.read_toolpath(cli_outputs / "plan" / "toolpath.npy")
    # A path read from a file does not know its plan's standoff: give it, as
    # the job file gives `nde5d check` plan.standoff.
    certificate = nde5d.check(path, mesh, job["motion"], obstacles=[CELL / "table.ply"],
                              standoff=job["plan"]["standoff"], robot=job["robot"],
                              post=job["post"])
    assert certificate.json == (cli_outputs / "check" / "certificate.json").read_text()


def test_solve_and_post_give_the_cli_joints_and_program(cli_outputs):
    job = load_job("cell")
    path = nde5d.read_toolpath(cli_outputs / "plan" / "toolpath.npy")
    solution = nde5d.solve(path, job["robot"])
    assert solution.joints_csv == (cli_outputs / "solve" / "joints.csv").read_text()
    assert solution.json == (cli_outputs / "solve" / "solve.json").read_text()
    files = nde5d.post(path, job["robot"], job["post"])
    for name, text in files.items():
        assert text == (cli_outputs / "post" / name).read_text(), name
