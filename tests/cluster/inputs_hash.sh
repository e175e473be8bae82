#!/usr/bin/env bash
# The hash of what the SLURM test depends on beyond the package (the workflow, the profiles, the
# test itself, the pinned plugin): .ci/run reruns the SLURM test whenever it differs from the hash
# recorded in tests/cluster/last_passed by the last green run of `make test-slurm`.
set -euo pipefail
cd "$(dirname "$0")/../.."
git ls-files -z Snakefile workflow profiles tests/cluster pyproject.toml requirements-lock.txt \
  | grep -zv '^tests/cluster/last_passed$' | sort -z | xargs -0 sha256sum | sha256sum | cut -d' ' -f1
