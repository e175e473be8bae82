"""CF-1.11 by compliance-checker itself (a test dependency): what its ``cf:1.11`` test finds in
a netCDF file, as the tests assert it."""
from __future__ import annotations


def _flat(results):
    for r in results:
        yield r
        yield from _flat(r.children or [])


def cf_problems(path) -> dict:
    """``{"errors": [...], "warnings": [...], "crashes": [...]}`` of compliance-checker's
    cf:1.11 test on ``path``: the failed checks of high (3) and medium (2) priority, each
    ``"<section>: <message>"``, and the checks that raised instead of answering."""
    from compliance_checker.runner import CheckSuite

    CheckSuite.load_all_available_checkers()
    suite = CheckSuite()
    results, crashes = suite.run_all(suite.load_dataset(str(path)), ["cf:1.11"], skip_checks=[])["cf:1.11"]
    out = {"errors": [], "warnings": [], "crashes": sorted(crashes)}
    for r in _flat(results):
        value = r.value
        failed = (value[0] < value[1]) if isinstance(value, tuple) else (value is False)
        if failed and r.weight >= 2:
            out["errors" if r.weight >= 3 else "warnings"] += [f"{r.name}: {m}" for m in (r.msgs or ["(no message)"])]
    return out


def assert_cf_clean(*paths) -> None:
    """No error, no warning and no crash of cf:1.11 on each file."""
    found = {str(p): cf_problems(p) for p in paths}
    bad = {p: f for p, f in found.items() if any(f.values())}
    assert not bad, bad
