"""One LocalCluster of 2 processes per test module (127.0.0.1, no dashboard), as campaigns use it."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    from robtest.campaign.engine import local_cluster

    with local_cluster(2) as cluster:
        with distributed.Client(cluster) as c:
            yield c


@pytest.fixture
def ready(client):
    """The module's client once both workers are up (a test may have killed one)."""
    client.wait_for_workers(2, timeout=60)
    return client
