"""Shared fixtures: the paper's config, a scenario built from it, the repository root."""

from pathlib import Path

import pytest
import yaml

from flockpipe.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def config() -> dict:
    with open(ROOT / "config" / "config.yaml") as fh:
        return yaml.safe_load(fh)


@pytest.fixture(scope="session")
def scenario(config) -> Scenario:
    return Scenario.from_config(config, traj="eight")
