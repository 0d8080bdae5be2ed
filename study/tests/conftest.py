import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "study"))


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    """The packaged FMUs and the release runner, as scripts/test.sh leaves them."""
    d = ROOT / "target/fmu"
    for f in ("LuGreMover.fmu", "AdaptiveController.fmu"):
        assert (d / f).is_file(), f"{d / f} missing: run `cargo run --release -- package` first"
    assert (ROOT / "target/release/lugre-servo").is_file(), "build the runner: cargo build --release"
    return d


@pytest.fixture(scope="session")
def pair(fmu_dir):
    from lugre_study import fmus

    return fmus.load_pair(fmu_dir)
