"""ParaView files (post.paraview, `modalrub export`) read back with meshio."""

import re
import xml.etree.ElementTree as ET

import meshio
import numpy as np

from contact import read_sweep
from modalrub.cli import main
from rom import read_modes
from tests.post.synthetic import R_B, write_case


def test_export_writes_what_the_results_hold(tmp_path, capsys):
    case_dir = write_case(tmp_path, sweep=True)
    assert main(["export", str(case_dir), "--frames", "7"]) == 0
    out = case_dir / "out" / "paraview"
    assert "tips-" in capsys.readouterr().out
    for name in ("disk", "casing"):
        modes = read_modes(case_dir / "out" / "modes" / f"{name}.npz")
        mesh = meshio.read(out / f"{name}-pair.vtu")
        np.testing.assert_allclose(mesh.points[:, :2], modes.points)
        assert mesh.cells[0].data.shape == modes.cells.shape
        for i in range(2):  # the pair's displacement, in the plane
            d = mesh.point_data[f"mode_{i + 1}"]
            np.testing.assert_allclose(d[:, :2], modes.pair_displacement[:, :, i])
            assert not d[:, 2].any()
    sweep = read_sweep(case_dir / "out")
    index = int(np.argmin(np.abs(sweep.omega - sweep.critical_speed_numerical)))
    pvd = out / f"tips-{index:03d}.pvd"
    entries = ET.parse(pvd).getroot().findall("./Collection/DataSet")
    assert len(entries) == 7
    run = sweep.simulation(index)
    for e in (entries[0], entries[-1]):
        t = float(e.get("timestep"))
        i = int(np.argmin(np.abs(run.time - t)))
        frame = meshio.read(out / e.get("file"))
        # the tips in the fixed frame: radius R_b, angle Omega t + theta_j
        beta = run.omega * t + run.blade_angles
        np.testing.assert_allclose(frame.points[:, 0], R_B * np.cos(beta), atol=1e-12)
        np.testing.assert_allclose(frame.points[:, 1], R_B * np.sin(beta), atol=1e-12)
        np.testing.assert_allclose(frame.point_data["gap"], run.gap[i])
        np.testing.assert_allclose(frame.point_data["friction_force"],
                                   run.friction * run.normal_force[i])
    assert re.fullmatch(r"frame-0006\.vtu", entries[-1].get("file").split("/")[-1])
    # no temporary folder left behind
    assert not list((case_dir / "out").glob(".paraview.*"))


def test_export_refuses_speeds_it_cannot_export_and_follows_the_umask(tmp_path, capsys):
    # a non-finite, non-positive or unswept --speed is bad input (exit 2, one line; nan was
    # taken and inf exported the lowest speed); the folder's mode is the user's umask (it
    # was mkdtemp's 0700)
    import os

    case_dir = write_case(tmp_path, sweep=True)
    sweep = read_sweep(case_dir / "out")
    lo, hi = float(sweep.omega.min()), float(sweep.omega.max())
    for speed, words in (("nan", "expected a speed in rad/s > 0, got nan"),
                         ("inf", "expected a speed in rad/s > 0, got inf"),
                         ("-1", "expected a speed in rad/s > 0, got -1"),
                         (f"{2 * hi:g}", f"in [{lo:.2f}, {hi:.2f}] rad/s, got {2 * hi:g}")):
        assert main(["export", str(case_dir), "--speed", speed]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and words in err[0], err
    assert not (case_dir / "out" / "paraview").exists()
    old = os.umask(0o022)
    try:
        assert main(["export", str(case_dir), "--speed", f"{lo:g}"]) == 0
    finally:
        os.umask(old)
    assert (case_dir / "out" / "paraview").stat().st_mode & 0o777 == 0o755
