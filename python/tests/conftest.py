# Shared fixtures: the CLI built beside the module (FL_CLI, set by CTest) and the public meshes
# of ../shared/data (FL_SHARED_DATA_DIR); tests that need either skip with a reason when absent.
import os
import pathlib

import pytest

HERE = pathlib.Path(__file__).resolve().parent


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("FL_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("FL_CLI (the featurelines executable) not set; run through ctest")
    return path


@pytest.fixture(scope="session")
def shared_data():
    d = pathlib.Path(os.environ.get("FL_SHARED_DATA_DIR", HERE.parents[2] / "shared" / "data"))
    if not d.is_dir():
        pytest.skip(f"public meshes not found at {d}")
    return d
