"""fmu-manipulation-toolbox (pinned in requirements.txt) on the packaged archives:
`fmutool -check` finds no error in either FMU, and `fmucontainer` builds a container from
LuGreServo.ssp without reporting an unconnected input (the system's connectors drive m_load,
x_ref, v_ref and a_ref)."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent


def run(tool, *args, cwd=None):
    p = subprocess.run([str(BIN / tool), *args], capture_output=True, text=True, cwd=cwd,
                       timeout=300)
    return p.returncode, p.stdout + p.stderr


@pytest.mark.parametrize("name", ["LuGreMover", "AdaptiveController"])
def test_fmutool_check_reports_no_error(fmu_dir, name):
    rc, out = run("fmutool", "-input", str(fmu_dir / f"{name}.fmu"), "-check")
    print(out)
    assert rc == 0
    assert "compliant with FMI-2.0" in out
    assert "No semantic error" in out
    assert not [line for line in out.splitlines() if line.startswith("ERROR")]


def test_fmucontainer_builds_the_ssp_with_every_input_driven(fmu_dir, tmp_path):
    shutil.copy(fmu_dir / "LuGreServo.ssp", tmp_path)
    rc, out = run("fmucontainer", "-container", "LuGreServo.ssp:0.001", cwd=tmp_path)
    print(out)
    assert rc == 0
    assert not [line for line in out.splitlines() if line.startswith("ERROR")]
    assert "is not connected" not in "\n".join(
        line for line in out.splitlines() if "Input" in line)
    assert (tmp_path / "LuGreServo.fmu").is_file()
