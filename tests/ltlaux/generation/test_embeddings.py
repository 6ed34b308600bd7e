"""Encoders, the checksummed embedding cache, and description sources."""

from __future__ import annotations

import base64
import json
import re
from types import SimpleNamespace as O

import numpy as np
import pytest
from hypothesis import given

from ltlaux.generation.descriptions import (
    CATALOGUE,
    MASKED,
    NAMES,
    ZONE_SYNONYMS,
    DescriptionSource,
    describe,
    mask_zones,
    resolve_source,
)
from ltlaux.generation.embeddings import (
    CacheWarning,
    EmbeddingCache,
    Encoder,
    HashingEncoder,
    SentenceTransformerEncoder,
    cosine_similarity,
    encoder_id,
    normalise_rows,
)
from ltlaux.errors import ConfigError, EncoderError
from tests.strategies import gen_texts

TEXTS = ["a kitchen cooking pot", "a bathroom towel", "a kitchen cooking pan"]


# -- the hashing encoder ----------------------------------------------------------------


@given(gen_texts())
def test_hashing_encoder_rows_are_unit_and_deterministic(texts):
    a = HashingEncoder(dim=32).encode(texts)
    b = HashingEncoder(dim=32).encode(texts)
    assert a.shape == (len(texts), 32)
    assert np.allclose(np.linalg.norm(a, axis=1), 1.0, atol=1e-5)
    assert np.array_equal(a, b)


def test_hashing_encoder_shared_words_are_closer():
    v = HashingEncoder(dim=128).encode(TEXTS)
    sim = v @ v.T
    assert sim[0, 2] > sim[0, 1]


def test_encoders_satisfy_the_protocol():
    assert isinstance(HashingEncoder(), Encoder)
    assert isinstance(SentenceTransformerEncoder(cache=False), Encoder)
    assert encoder_id(O(encode=lambda t: None)) == "types.SimpleNamespace"


def test_encode_rejects_a_bare_string_and_non_text():
    with pytest.raises(EncoderError, match=re.escape("expected a sequence of texts, got the string 'abc'")):
        HashingEncoder().encode("abc")
    with pytest.raises(EncoderError, match=re.escape("expected text, got int 3")):
        HashingEncoder().encode(["a", 3])


def test_normalise_rows_rejects_bad_arrays():
    with pytest.raises(EncoderError, match=re.escape("expected a 2-D array of embeddings, got shape (3,)")):
        normalise_rows(np.ones(3))
    with pytest.raises(EncoderError, match=re.escape("expected finite embeddings, got NaN or infinite values")):
        normalise_rows(np.array([[np.nan, 1.0]]))
    with pytest.raises(EncoderError, match=re.escape("expected non-zero embeddings, got a zero vector")):
        normalise_rows(np.zeros((1, 2)))


def test_cosine_similarity_matches_a_direct_computation():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(3, 5)), rng.normal(size=(4, 5))
    direct = np.array([[x @ y / np.linalg.norm(x) / np.linalg.norm(y) for y in b] for x in a])
    assert np.allclose(cosine_similarity(a, b), direct)


# -- the on-disk cache ------------------------------------------------------------------


def test_cache_serves_second_encode_without_recomputing(tmp_path):
    enc = HashingEncoder(dim=16, cache=tmp_path)
    first = enc.encode(TEXTS)
    assert enc.calls == 3
    again = HashingEncoder(dim=16, cache=tmp_path)
    second = again.encode(TEXTS + TEXTS[:1])
    assert again.calls == 0
    assert np.array_equal(second[:3], first) and np.array_equal(second[3], first[0])


def test_cache_is_keyed_by_model_and_text(tmp_path):
    cache = EmbeddingCache(tmp_path)
    HashingEncoder(dim=16, cache=cache).encode(["fridge"])
    other = HashingEncoder(dim=8, cache=cache)
    assert other.encode(["fridge"]).shape == (1, 8)
    assert other.calls == 1
    assert cache.embedding_path("a", "x") != cache.embedding_path("b", "x")
    assert cache.embedding_path("a", "x") != cache.embedding_path("a", "y")


def _entry_file(tmp_path, enc, text):
    return enc.cache.embedding_path(enc.model_id, text)


CORRUPTIONS = {
    "flipped data": lambda e: {**e, "data": base64.b64encode(b"\x00" * len(base64.b64decode(e["data"]))).decode()},
    "wrong checksum": lambda e: {**e, "sha256": "0" * 64},
    "other text": lambda e: {**e, "text": "something else"},
    "other model": lambda e: {**e, "model": "another-model"},
    "bad dtype": lambda e: {**e, "dtype": "<f8"},
    "unknown format": lambda e: {**e, "format": 99},
}


@pytest.mark.parametrize("how", sorted(CORRUPTIONS))
def test_corrupted_cache_entry_is_reported_and_recomputed(tmp_path, how):
    enc = HashingEncoder(dim=16, cache=tmp_path)
    fresh = enc.encode(["a cooking pot"])
    path = _entry_file(tmp_path, enc, "a cooking pot")
    entry = json.loads(path.read_text())
    path.write_text(json.dumps(CORRUPTIONS[how](entry)))
    again = HashingEncoder(dim=16, cache=tmp_path)
    with pytest.warns(CacheWarning, match=r"corrupted cache entry .* recomputing"):
        out = again.encode(["a cooking pot"])
    assert again.calls == 1
    assert np.array_equal(out, fresh)
    # the entry was rewritten and is trusted again
    third = HashingEncoder(dim=16, cache=tmp_path)
    assert np.array_equal(third.encode(["a cooking pot"]), fresh) and third.calls == 0


@pytest.mark.parametrize("garbage", [b"", b"{not json", b"\xff\xfe\x00", b"[1, 2]"])
def test_unparseable_cache_file_is_reported_and_recomputed(tmp_path, garbage):
    enc = HashingEncoder(dim=16, cache=tmp_path)
    fresh = enc.encode(["a towel"])
    _entry_file(tmp_path, enc, "a towel").write_bytes(garbage)
    again = HashingEncoder(dim=16, cache=tmp_path)
    with pytest.warns(CacheWarning, match="corrupted cache entry"):
        assert np.array_equal(again.encode(["a towel"]), fresh)
    assert again.calls == 1


def test_cache_never_trusts_a_vector_with_valid_checksum_but_wrong_key(tmp_path):
    """An entry copied over another key's file has a valid checksum but names another text."""
    enc = HashingEncoder(dim=16, cache=tmp_path)
    enc.encode(["pot", "towel"])
    pot, towel = (_entry_file(tmp_path, enc, t) for t in ("pot", "towel"))
    towel.write_bytes(pot.read_bytes())
    again = HashingEncoder(dim=16, cache=tmp_path)
    with pytest.warns(CacheWarning, match=re.escape("(entry belongs to another key)")):
        out = again.encode(["towel"])
    assert np.array_equal(out, HashingEncoder(dim=16).encode(["towel"]))


def test_unwritable_cache_warns_and_still_encodes(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    enc = HashingEncoder(dim=8, cache=blocker / "sub")
    with pytest.warns(CacheWarning, match="could not write the cache in .*; continuing without writing it") as got:
        assert enc.encode(["a", "b", "c"]).shape == (3, 8)
    assert len([w for w in got if issubclass(w.category, CacheWarning)]) == 1     # once, not once per entry


def test_default_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("LTLAUX_CACHE", str(tmp_path / "c"))
    assert EmbeddingCache().directory == tmp_path / "c"
    monkeypatch.delenv("LTLAUX_CACHE")
    assert EmbeddingCache().directory.parts[-2:] == (".cache", "ltlaux")


def test_every_default_cache_honours_ltlaux_cache(monkeypatch, tmp_path):
    """Encoders, the process default and the CLI's encoder all put their cache under $LTLAUX_CACHE."""
    import argparse

    from ltlaux.commands.generate import add_catalogue_args, make_encoder
    from ltlaux.generation.embeddings import default_encoder

    monkeypatch.setenv("LTLAUX_CACHE", str(tmp_path / "env-cache"))
    parser = argparse.ArgumentParser()
    add_catalogue_args(parser)
    encoders = [SentenceTransformerEncoder(), default_encoder(), HashingEncoder(cache=True),
                make_encoder(parser.parse_args([]))]
    assert [e.cache.directory for e in encoders] == [tmp_path / "env-cache"] * 4
    HashingEncoder(cache=True).encode(["a kitchen pot"])
    assert len(list((tmp_path / "env-cache" / "embeddings").rglob("*.json"))) == 1


# -- description sources ----------------------------------------------------------------


def test_builtin_sources():
    objs = [O(name="kitchen_cabinet", zone="kitchen", description="A cupboard."),
            O(name="bath_towel", zone="bathroom", description="")]
    assert describe(objs) == ("A cupboard.", "bath towel")
    assert describe(objs, "names") == ("kitchen cabinet", "bath towel")
    assert resolve_source("descriptions") is CATALOGUE and resolve_source("names") is NAMES


def _words(text):
    return re.findall(r"[a-z]+", text.lower().replace("_", " ").replace("-", " "))


def test_masking_removes_every_zone_word_from_every_default_description():
    import homegrid

    house = homegrid.load_house().catalogue
    zone_words = {w for o in house for w in o.zone.split("_")} - {"room"}
    assert zone_words == {"kitchen", "bathroom", "living", "bedroom"}
    originals, masked = describe(house), describe(house, "masked")
    assert sum(any(w in zone_words for w in _words(t)) for t in originals) == len(house)  # all name a room
    for obj, orig, text in zip(house, originals, masked):
        own = " ".join(obj.name.split("_"))
        text_wo_own = re.sub(rf"\b{own}(e?s)?\b", " ", " ".join(_words(text)))  # the own name is never masked
        orig = re.sub(rf"\b{own}(e?s)?\b", " ", " ".join(_words(orig)))
        assert not zone_words & set(_words(text_wo_own)), text
        text = text_wo_own
        low = " ".join(_words(text))
        for words in ZONE_SYNONYMS.values():
            for w in words:
                assert re.search(rf"\b{' '.join(_words(w))}s?\b", low) is None, (w, text)
        # everything else is kept, in order: only room words were replaced by "room"
        assert [w for w in _words(text) if w != "room"] == [
            w for w in _words(orig) if w not in zone_words | {"room"}]
    assert resolve_source("masked") is MASKED and MASKED.source_id == "masked"


def test_masking_uses_every_zone_of_the_catalogue_and_the_synonyms():
    cat = [O(name="rake", zone="garden_shed", description="A rake, kept in the Garden-Shed."),
           O(name="mop", zone="utility", description="A mop from the utility room, not the lounge's.")]
    assert describe(cat, "masked") == ("A rake, kept in the room.", "A mop from the room, not the room.")
    assert mask_zones("Living rooms, bathrooms and a kitchenette.") == "room, room and a room."
    assert mask_zones("A bath towel by the bed.") == "A bath towel by the bed."  # object words stay
    # a word of the object's own name is never masked
    assert describe([O(name="kitchen_cabinet", zone="kitchen", description="")], "masked") == ("kitchen cabinet",)


def test_masking_splits_multi_word_zones_and_keeps_the_own_name():
    cat = [O(name="garden_hose", zone="garden", description="The garden hose waters the garden beds."),
           O(name="desk_lamp", zone="home_office", description="A lamp for the home office desk, or any office."),
           O(name="sprinkler", zone="garden", description="Used with the garden hose in the back yard.")]
    assert describe(cat, "masked") == (
        "The garden hose waters the room beds.",
        "A lamp for the room desk, or any room.",
        "Used with the room hose in the room.",
    )


def test_unknown_source_and_bad_callable_output():
    with pytest.raises(ConfigError, match=re.escape(
            "expected a description source 'descriptions', 'names', 'masked' or a callable, got 3")):
        resolve_source(3)
    with pytest.raises(ConfigError, match=re.escape(
            "expected a non-empty description string for 'sink' from source 'blank', got ''")):
        describe([O(name="sink", zone="k", description="")], DescriptionSource.from_callable(lambda n: "", "blank"))


def test_callable_descriptions_are_cached_on_disk_with_a_source_id(tmp_path):
    calls = []

    def llm(name):
        calls.append(name)
        return f"a thing called {name}"

    cache = EmbeddingCache(tmp_path)
    objs = [O(name="sink", zone="k", description=""), O(name="tub", zone="b", description="")]
    first = describe(objs, DescriptionSource.from_callable(llm, source_id="llm-v1"), cache)
    second = describe(objs, DescriptionSource.from_callable(llm, source_id="llm-v1"), cache)
    assert first == second == ("a thing called sink", "a thing called tub")
    assert calls == ["sink", "tub"]
    # without a source id nothing is persisted: a fresh source asks again
    describe(objs, DescriptionSource.from_callable(llm), cache)
    describe(objs, DescriptionSource.from_callable(llm), cache)
    assert calls == ["sink", "tub"] * 3


def test_corrupted_description_entry_is_reported_and_recomputed(tmp_path):
    cache = EmbeddingCache(tmp_path)
    src = lambda: DescriptionSource.from_callable(lambda n: f"about {n}", source_id="s")  # noqa: E731
    describe([O(name="sink", zone="k", description="")], src(), cache)
    path = cache.description_path("s", "sink")
    entry = json.loads(path.read_text())
    path.write_text(json.dumps({**entry, "description": "tampered"}))
    with pytest.warns(CacheWarning, match=re.escape("(checksum mismatch); recomputing")):
        assert describe([O(name="sink", zone="k", description="")], src(), cache) == ("about sink",)
    assert cache.get_description("s", "sink") == "about sink"


# -- the real model (loaded once per process) --------------------------------------------


def test_unknown_model_is_an_encoder_error(tmp_path):
    enc = SentenceTransformerEncoder(model=str(tmp_path / "no-such-model"), cache=False)
    with pytest.raises(EncoderError, match=re.escape(
            f"expected a sentence-transformers model path or name that loads offline, got "
            f"{str(tmp_path / 'no-such-model')!r} (")):
        enc.encode(["x"])


def test_model_ids():
    from ltlaux.generation.embeddings import default_model_path

    default = SentenceTransformerEncoder(cache=False)
    assert SentenceTransformerEncoder(model=default_model_path(), cache=False).model_id == default.model_id
    assert SentenceTransformerEncoder(model="some/hub-name", cache=False).model_id == "name:some/hub-name"


@pytest.mark.slow
def test_minilm_embeddings_are_unit_and_cached(tmp_path):
    enc = SentenceTransformerEncoder(cache=tmp_path, threads=1)
    assert enc.load() is SentenceTransformerEncoder(cache=False).load()  # once per process
    v = enc.encode(["a kitchen cabinet", "a bathroom cabinet", "a kitchen cabinet"])
    assert v.shape == (3, 384)
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-5)
    assert np.array_equal(v[0], v[2])
    cached = SentenceTransformerEncoder(cache=tmp_path).encode(["a bathroom cabinet"])
    assert np.array_equal(cached[0], v[1])
    assert len(list((tmp_path / "embeddings").rglob("*.json"))) == 2


def test_builtin_sources_read_each_catalogue_afresh():
    """Two catalogues with one name but different descriptions: no stale memo across them."""
    a = [O(name="sink", zone="kitchen", description="A kitchen sink.")]
    b = [O(name="sink", zone="bathroom", description="A bathroom sink.")]
    assert describe(a) == ("A kitchen sink.",) and describe(b) == ("A bathroom sink.",)
