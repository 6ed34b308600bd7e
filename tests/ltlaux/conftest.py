"""Fixtures shared by the ltlaux tests: the real MiniLM encoder and the default house."""

from __future__ import annotations

import pytest

from ltlaux.generation.embeddings import SentenceTransformerEncoder


@pytest.fixture(scope="session")
def minilm(tmp_path_factory):
    """all-MiniLM-L6-v2 from the local package, one thread, a cache of this session."""
    return SentenceTransformerEncoder(cache=tmp_path_factory.mktemp("minilm-cache"), threads=1)


@pytest.fixture(scope="session")
def house():
    """The default house's catalogue."""
    import homegrid

    return homegrid.make().unwrapped.catalogue
