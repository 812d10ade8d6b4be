"""Shared fixtures: scenes built from TOML snippets, and quiet NGSolve."""

import os

import pytest

os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")


@pytest.fixture
def scene_from():
    """Build a scene from TOML text (the tests' way to state just what they change)."""
    from ngslce.scene import loads_scene

    return loads_scene
