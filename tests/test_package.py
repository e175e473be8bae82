"""Package-level behaviour: the Numba cache location."""


def test_numba_cache_is_keyed_on_every_source_file(tmp_path):
    # numba only notices edits of a cached function's own file; the cache directory
    # follows the hash of all sources, so an edited kernel cannot run stale in its callers
    import os
    import shutil

    import rotorstudy

    pkg = tmp_path / "pkg"
    shutil.copytree(os.path.dirname(rotorstudy.__file__), pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = rotorstudy._source_hash(pkg)
    assert before == rotorstudy._source_hash(pkg)
    kernels = pkg / "forces" / "kernels.py"
    kernels.write_text(kernels.read_text() + "\n# edited\n")
    assert rotorstudy._source_hash(pkg) != before
    assert os.environ["NUMBA_CACHE_DIR"].endswith(rotorstudy._source_hash())
