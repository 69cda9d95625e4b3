"""The readers under fuzzing (hypothesis): mutated copies of small valid files are read or
refused with the project's own error, never anything else. The long run, 100,000 inputs a
reader with hang and memory limits, is benchmarks/fuzz.py; this is its short form."""

import sys
import tempfile
from pathlib import Path

import pytest

hypothesis = pytest.importorskip("hypothesis", reason="hypothesis (the test extra) is not installed")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import fuzz  # noqa: E402

READERS = fuzz.readers()
SEEDS = {}
OPS = st.lists(st.tuples(st.integers(0, 7), st.floats(0, 1), st.floats(0, 1), st.integers(0, 1 << 16)), min_size=1, max_size=4)


def _seeds(name):
    if name not in SEEDS:
        if name == "bag":
            pytest.importorskip("rosbags", reason="the 'bags' extra (rosbags) is not installed")
        SEEDS[name] = READERS[name].seeds()
    return SEEDS[name]


@pytest.mark.parametrize("name", list(READERS))
def test_the_seed_files_are_read(name, tmp_path):
    """Unmutated, every seed is a valid file its reader takes (else the fuzzing says nothing)."""
    for files in _seeds(name):
        for old in tmp_path.iterdir():
            old.unlink()
        fuzz.run_one(READERS[name], files, tmp_path)


@pytest.mark.parametrize("name", list(READERS))
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture], database=None)
@given(which=st.integers(0, 7), ops=OPS, pick=st.integers(0, 7), gzip_text=st.booleans())
def test_a_mutated_file_is_read_or_refused_clearly(name, which, ops, pick, gzip_text):
    reader, seeds = READERS[name], _seeds(name)
    files = fuzz.apply(seeds[which % len(seeds)], ops, pick, gzip_text)
    with tempfile.TemporaryDirectory() as folder:
        try:
            fuzz.run_one(reader, files, Path(folder))
        except reader.allowed:
            pass  # refused, in one line that names the file


def test_the_mutations_change_the_input():
    """Each kind of mutation changes a file (a fuzzer whose mutations do nothing finds nothing)."""
    data = b"FLASER 3 1.0 2.0 3.0 0 0 0 0 0 0 0 host 0\n" * 3
    for kind in range(8):
        assert fuzz.mutate(data, [(kind, 0.3, 0.5, 3)]) != data, kind
