from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENGINE = ROOT / "config" / "engine.yaml"


@pytest.fixture(scope="session")
def engine_path():
    return ENGINE


@pytest.fixture(scope="session")
def paper_engine():
    from rotorstudy.engine import load_engine

    return load_engine(ENGINE)
