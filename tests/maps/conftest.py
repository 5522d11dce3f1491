"""Fixtures of the map library's tests."""

import pytest


@pytest.fixture(params=["one", "entry", "all"])
def how(request) -> str:
    """Run each insert test through insert_single, insert_entry and insert (the batch)."""
    return request.param
