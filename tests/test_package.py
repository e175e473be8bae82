"""Package-level behaviour: the Numba cache location."""


def test_numba_cache_is_keyed_on_every_kernel_source_file(tmp_path):
    # numba only notices edits of a cached function's own file; the cache directory
    # follows the hash of the kernel packages' sources, so an edited kernel cannot run stale
    # in its callers, and an edit elsewhere does not recompile
    import os
    import shutil

    import rotorstudy

    pkg = tmp_path / "pkg"
    shutil.copytree(os.path.dirname(rotorstudy.__file__), pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = rotorstudy._source_hash(pkg)
    assert before == rotorstudy._source_hash(pkg)
    kernels = pkg / "forces" / "bearing.py"
    kernels.write_text(kernels.read_text() + "\n# edited\n")
    assert rotorstudy._source_hash(pkg) != before
    edited = rotorstudy._source_hash(pkg)
    plots = pkg / "plots" / "sweeps.py"
    plots.write_text(plots.read_text() + "\n# edited\n")
    assert rotorstudy._source_hash(pkg) == edited
    assert os.environ["NUMBA_CACHE_DIR"].endswith(rotorstudy._source_hash())


def _leaf_modules():
    """``LEAF_MODULES`` of workflow/rules/common.smk (dotted names under rotorstudy -> files)."""
    import ast
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "workflow" / "rules" / "common.smk").read_text()
    return ast.literal_eval(re.search(r"^LEAF_MODULES = (\{.*?\})$", text, re.S | re.M).group(1))


LEAVES = set(_leaf_modules())


def _rotorstudy_imports(path, pkg=None):
    """The rotorstudy modules a file imports, as dotted names under ``rotorstudy`` (``plots``,
    ``study.sfd``); relative imports are resolved against the file's place in ``pkg``."""
    import ast

    here = [] if pkg is None else list(path.relative_to(pkg).parent.parts)
    mods = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            name = node.module or ""
            if name.startswith("rotorstudy"):
                base = name.split(".")[1:]
            elif node.level:
                base = here[:len(here) - (node.level - 1)] + (name.split(".") if name else [])
            else:
                continue
            if base:
                mods.add(".".join(base))
            mods.update(".".join(base + [a.name]) for a in node.names)  # from .study import sfd
        elif isinstance(node, ast.Import):
            mods.update(a.name.split(".", 1)[1] for a in node.names if a.name.startswith("rotorstudy."))
    return mods


def _imports_leaf(mods) -> set:
    return {leaf for leaf in LEAVES for m in mods if m == leaf or m.startswith(leaf + ".")}


def test_core_modules_import_no_leaf_module():
    # the workflow's code dependencies assume it: a rule reruns on a leaf module (plots, the SFD
    # study, ...) only if its script imports it, so no module that every rule depends on may import one
    from pathlib import Path

    import rotorstudy

    pkg = Path(rotorstudy.__file__).parent
    leaf_files = {f for files in _leaf_modules().values() for f in files}
    for path in pkg.rglob("*.py"):
        if path.relative_to(pkg).as_posix() in leaf_files:
            continue
        assert not _imports_leaf(_rotorstudy_imports(path, pkg)), f"{path} imports a leaf module"


def test_leaf_modules_list_the_leaves_they_import():
    # a leaf that imports another leaf must list its files, or editing the second would not rerun
    # the first's rules
    from pathlib import Path

    import rotorstudy

    pkg = Path(rotorstudy.__file__).parent
    leaves = _leaf_modules()
    for leaf, files in leaves.items():
        # a module leaf is its file; a package leaf (conclusions) every file of its folder
        own = leaf.replace(".", "/")
        paths = [pkg / f for f in files if f == own + ".py" or f.startswith(own + "/")]
        assert paths, f"{leaf}: its own file(s) are not among {files}"
        if (pkg / own).is_dir():  # every file of a package leaf, or an edit of one would rerun nothing
            missing = {p.relative_to(pkg).as_posix() for p in (pkg / own).rglob("*.py")} - set(files)
            assert not missing, f"{leaf}: {sorted(missing)} are not listed in LEAF_MODULES"
        for path in paths:
            for other in _imports_leaf(_rotorstudy_imports(path, pkg)) - {leaf}:
                assert set(leaves[other]) <= set(files), f"{leaf} imports {other} but does not list its files"


def test_workflow_scripts_name_their_leaf_modules_as_the_rules_read_them():
    # common.smk finds a script's leaf modules by the text 'rotorstudy.<leaf>'
    import re
    from pathlib import Path

    scripts = Path(__file__).resolve().parents[1] / "workflow" / "scripts"
    for path in scripts.glob("*.py"):
        used = _imports_leaf(_rotorstudy_imports(path))
        found = {m for m in LEAVES if re.search(rf"\brotorstudy\.{re.escape(m)}\b", path.read_text())}
        assert used <= found, f"{path.name} imports {used - found} in a form the rules do not see"


def test_version_names_the_code_revision():
    import subprocess
    import sys

    import rotorstudy
    from rotorstudy.io import code_revision

    out = subprocess.run([sys.executable, "-m", "rotorstudy.cli", "--version"], capture_output=True, text=True,
                         check=True).stdout
    assert out.startswith(f"rotorstudy {rotorstudy.__version__} (") and code_revision() in out
    rev = code_revision()
    assert rev == "unknown" or len(rev.removesuffix("+dirty")) == 40


def test_the_compile_notice_is_keyed_to_this_checkout(tmp_path):
    """Two checkouts of one version share the cache folder of its source hash, but Numba keeps
    each checkout's kernels apart (by the source folder's path): a copy of the package whose
    kernels were never compiled is told so, although this checkout's are."""
    import os
    import shutil
    import subprocess
    import sys

    import rotorstudy
    from rotorstudy.solver import build_system, case_from_dict, start_state, advance

    from conftest import ENGINE

    s = build_system(case_from_dict(dict(engine=str(ENGINE), speed_ratio=1.5)), 9000.0)
    advance(s, start_state(s), 2)  # this checkout's integrator, compiled (or loaded from its cache)
    assert rotorstudy.kernels_compiled()
    copy = tmp_path / "elsewhere" / "rotorstudy"
    shutil.copytree(os.path.dirname(rotorstudy.__file__), copy, ignore=shutil.ignore_patterns("__pycache__"))
    env = dict(os.environ, PYTHONPATH=str(copy.parent))
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", "import rotorstudy; print(rotorstudy.__file__, rotorstudy.kernels_compiled())"],
                         capture_output=True, text=True, env=env, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    path, compiled = out.stdout.split()
    assert path.startswith(str(copy)) and compiled == "False"


def test_the_light_jobs_modules_import_no_numba():
    """The gathers, overviews, figures and tables read results through io, comparison and plots:
    importing Numba there costs each such job about 0.12 s for nothing (the 0-1 kernel lives in
    analysis.zero_one, imported only when the test runs, for that reason)."""
    import subprocess
    import sys

    code = ("import sys, rotorstudy.io, rotorstudy.comparison, rotorstudy.plots, rotorstudy.analysis.regimes\n"
            "print(sorted(m for m in sys.modules if m == 'numba' or m.startswith('numba.')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def _module_graph():
    """Every module of the package (dotted, under ``rotorstudy``; a package by its name) and the
    package modules it imports anywhere in its file, inside functions too (what an import at
    call time hides from Python's own cycle errors). A package's ``__init__`` counts as a module
    only where it is imported by name; its own imports of the lazy-names helper are left out."""
    from pathlib import Path

    import rotorstudy

    pkg = Path(rotorstudy.__file__).parent
    names = {}
    for path in pkg.rglob("*.py"):
        rel = path.relative_to(pkg).with_suffix("")
        parts = list(rel.parts[:-1]) if rel.name == "__init__" else list(rel.parts)
        names[".".join(parts)] = path
    graph = {}
    for mod, path in names.items():
        graph[mod] = {m for m in _rotorstudy_imports(path, pkg) if m in names and m != mod and m != ""}
    return graph


def test_the_package_has_no_import_cycle():
    """No module imports, at load or at call time, a module that imports it back (through any
    chain): the layers of ARCHITECTURE.md flow one way. Strongly connected components by Tarjan."""
    graph = _module_graph()
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


def test_the_cycle_finder_sees_a_cycle_made_inside_a_function(tmp_path, monkeypatch):
    """The test above can fail: two modules that import each other, one of them at call time."""
    import rotorstudy

    pkg = tmp_path / "rotorstudy"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import g\n")
    (pkg / "b.py").write_text("def g():\n    from .a import g\n    return g\n")
    monkeypatch.setattr(rotorstudy, "__file__", str(pkg / "__init__.py"))
    graph = _module_graph()
    assert graph["a"] == {"b"} and graph["b"] == {"a"}


def test_no_function_over_120_lines_and_no_module_over_600():
    """The size rules of the style guide, over every file of the package (decorators counted)."""
    import ast
    from pathlib import Path

    import rotorstudy

    pkg = Path(rotorstudy.__file__).parent
    long = []
    for path in pkg.rglob("*.py"):
        text = path.read_text()
        if len(text.splitlines()) > 600:
            long.append(f"{path.relative_to(pkg)}: {len(text.splitlines())} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                first = min([node.lineno] + [d.lineno for d in node.decorator_list])
                if node.end_lineno - first + 1 > 120:
                    long.append(f"{path.relative_to(pkg)}:{node.name}: {node.end_lineno - first + 1} lines")
    assert not long, long
