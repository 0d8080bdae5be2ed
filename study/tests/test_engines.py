"""The engines: a local Dask cluster gives the rows of the local engine, bit for bit; a worker
killed mid-study loses no sample; an interrupted study resumes without running again what it had
finished; a spec the FMUs refuse stops before any sample runs."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from lugre_study import cli, engines

ROOT = Path(__file__).resolve().parents[2]

SPEC = """
[study]
name = "test"
seed = 11
samples = {samples}
cases = ["V", "VI"]

[scenario]
t_end = {t_end}
h = 1e-3

[plant]
sigma0 = {{ uniform = [0.8, 1.2], relative = true }}
load1_mass = {{ uniform = [0.5, 3.0] }}
load1_time = 0.5

[controller]
k = {{ normal = [1.0, 0.2], low = 0.5, high = 1.5 }}

[merit]
irms_at = [{t_end}]
settle_tol = [0.05]
"""


def write_spec(tmp_path: Path, samples=10, t_end=2.0, extra="") -> Path:
    p = tmp_path / "spec.toml"
    p.write_text(SPEC.format(samples=samples, t_end=t_end) + extra)
    return p


def run(spec_path, out, *args) -> int:
    return cli.main(["run", str(spec_path), "--out", str(out), *args])


def rows_of(out: Path) -> list[str]:
    return (out / "samples.csv").read_text().splitlines()


@pytest.fixture(scope="module")
def cluster():
    c = engines.local_cluster(2)
    yield c
    c.close()


def test_dask_cluster_gives_the_rows_of_the_local_engine(fmu_dir, cluster, tmp_path):
    spec_path = write_spec(tmp_path)
    assert run(spec_path, tmp_path / "local", "--threads", "2") == 0
    assert run(spec_path, tmp_path / "dask", "--scheduler", cluster.scheduler_address, "--chunk", "3") == 0
    local, dask = rows_of(tmp_path / "local"), rows_of(tmp_path / "dask")
    assert len(local) == 1 + 20 and local == dask
    assert (tmp_path / "local/samples.parquet").read_bytes() == (tmp_path / "dask/samples.parquet").read_bytes()
    header = local[0].split(",")
    outcome = header.index("outcome")
    assert all(r.split(",")[outcome] == "ok" for r in local[1:])
    summary = (tmp_path / "dask/summary.csv").read_text()
    assert "V,irms@2,10,0,0,10," in summary and "VI,irms@2,10,0,0,10," in summary


def test_a_killed_worker_loses_no_sample(fmu_dir, cluster, tmp_path):
    from distributed import Client

    spec_path = write_spec(tmp_path, samples=16, t_end=30.0)
    out = tmp_path / "dask"
    result = {}
    thread = threading.Thread(target=lambda: result.setdefault("rc", run(spec_path, out, "--scheduler", cluster.scheduler_address, "--chunk", "1")))
    with Client(cluster.scheduler_address) as client:
        thread.start()
        rows = out / "rows.jsonl"
        deadline = time.monotonic() + 120
        victim = None
        while victim is None and time.monotonic() < deadline:
            time.sleep(0.05)
            done = len(rows.read_text().splitlines()) - 1 if rows.exists() else 0
            busy = {w: keys for w, keys in client.processing().items() if keys}
            if done >= 2 and busy:
                victim = next(iter(busy))
        assert victim is not None, "the study never had a task in flight"
        pid = client.run(os.getpid, workers=[victim])[victim]
        os.kill(pid, signal.SIGKILL)
        thread.join(timeout=300)
    assert result.get("rc") == 0
    killed_while = done
    assert killed_while < 32, "the worker was killed after the study had finished"
    assert run(spec_path, tmp_path / "local") == 0
    assert rows_of(out) == rows_of(tmp_path / "local")
    assert json.loads((out / "run.json").read_text())["computed"] == 32


def test_an_interrupted_study_resumes_without_rerunning_what_it_finished(fmu_dir, tmp_path):
    spec_path = write_spec(tmp_path, samples=12, t_end=20.0)
    out = tmp_path / "resumed"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "study")}
    cmd = [sys.executable, "-m", "lugre_study", "run", str(spec_path), "--out", str(out), "--threads", "1"]
    proc = subprocess.Popen(cmd, env=env, stderr=subprocess.DEVNULL, start_new_session=True)
    rows = out / "rows.jsonl"
    while proc.poll() is None and not (rows.exists() and len(rows.read_text().splitlines()) > 4):
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # the driver and its runner, mid-study
    proc.wait()
    before = len(rows.read_text().splitlines()) - 1
    assert 4 <= before < 24, before
    with open(rows, "a") as f:
        f.write('{"index": 3, "case": "V", "outc')  # the line a killed run was writing
    # Resumed on another engine: the rows are the same whoever computes them.
    assert run(spec_path, out, "--dask-local", "2", "--chunk", "4") == 0
    assert json.loads((out / "run.json").read_text())["computed"] == 24 - before
    assert run(spec_path, tmp_path / "fresh", "--threads", "2") == 0
    assert rows_of(out) == rows_of(tmp_path / "fresh")


def test_another_spec_in_the_same_folder_is_not_mixed_in(fmu_dir, tmp_path, capsys):
    out = tmp_path / "o"
    assert run(write_spec(tmp_path, samples=2), out) == 0
    assert run(write_spec(tmp_path, samples=3), out) == 2
    assert "holds the rows of another study" in capsys.readouterr().err
    assert run(write_spec(tmp_path, samples=3), out, "--fresh") == 0
    assert len(rows_of(out)) == 1 + 6


@pytest.mark.parametrize(
    "extra, words",
    [
        ("vs = 0.0\n", "plant.vs: can give 0"),  # declared min 0 is allowed, the FMU refuses it
        ("sigma00 = 1.0\n", "plant.sigma00: LuGreMover has no parameter"),
    ],
)
def test_a_refused_spec_runs_nothing(fmu_dir, tmp_path, capsys, extra, words):
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(SPEC.format(samples=2, t_end=1.0).replace("load1_time = 0.5\n", "load1_time = 0.5\n" + extra))
    out = tmp_path / "o"
    assert run(spec_path, out) == 2
    err = capsys.readouterr().err
    assert not out.exists(), "nothing may be written before the spec is accepted"
    if "vs" in extra:
        assert "refused by the FMU" in err and "vs = 0: must be > 0" in err and "4 of 4 samples" in err
    else:
        assert words in err
