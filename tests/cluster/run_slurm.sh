#!/usr/bin/env bash
# End-to-end SLURM test on this machine (`make test-slurm`; .ci/run runs it when the workflow, the
# profiles or this test changed since its last green run, tests/cluster/last_passed).
# Installs Debian's slurmctld, slurmd, slurm-client and munge, starts a one-node cluster on
# 127.0.0.1, runs the tiny study through `--executor slurm`, checks that its gathered datasets
# equal those of a local run, checks that a job over its SLURM time limit fails with its log path
# reported while the other study completes, and stops the daemons it started.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
PY="${PY:-$ROOT/.venv/bin/python}"
RUN="$(mktemp -d /tmp/rotorstudy-slurm.XXXXXX)"
HOST="$(hostname -s)"
STARTED=()

cleanup() {
  for p in "${STARTED[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 1
  for p in "${STARTED[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  # put back the machine's own slurm.conf (srun inside jobs reads the default path)
  if [ -f "$RUN/slurm.conf.saved" ]; then cp "$RUN/slurm.conf.saved" /etc/slurm/slurm.conf; else rm -f /etc/slurm/slurm.conf; fi
}
trap cleanup EXIT

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurmctld slurmd slurm-client munge >/dev/null
fi
"$PY" -m pip install -q 'snakemake-executor-plugin-slurm>=1.0'

# munge: a fresh key and a private socket
mkdir -p "$RUN/munge" "$RUN/slurmd" "$RUN/state" /etc/slurm
dd if=/dev/urandom bs=1 count=1024 of="$RUN/munge/munge.key" 2>/dev/null
chmod 400 "$RUN/munge/munge.key"
MUNGE_SOCKET="$RUN/munge/munge.socket"
munged --key-file="$RUN/munge/munge.key" --socket="$MUNGE_SOCKET" --pid-file="$RUN/munge/munged.pid" \
  --log-file="$RUN/munge/munged.log" --seed-file="$RUN/munge/seed" -f
STARTED+=("$(cat "$RUN/munge/munged.pid")")

MEM=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
sed -e "s|@HOST@|$HOST|g" -e "s|@RUN@|$RUN|g" -e "s|@MEM@|$MEM|g" "$ROOT/tests/cluster/slurm.conf.in" > "$RUN/slurm.conf"
echo "AuthInfo=socket=$MUNGE_SOCKET" >> "$RUN/slurm.conf"
[ -f /etc/slurm/slurm.conf ] && cp /etc/slurm/slurm.conf "$RUN/slurm.conf.saved"
cp "$RUN/slurm.conf" /etc/slurm/slurm.conf   # srun inside the jobs looks here
export SLURM_CONF=/etc/slurm/slurm.conf

slurmctld -f "$SLURM_CONF" -L "$RUN/slurmctld.log"
sleep 2; STARTED+=("$(cat "$RUN/slurmctld.pid")")
slurmd -f "$SLURM_CONF" -L "$RUN/slurmd.log"
sleep 2; STARTED+=("$(cat "$RUN/slurmd.pid")")
for i in $(seq 30); do
  if sinfo -h -o %T 2>/dev/null | grep -qE "idle|mixed"; then break; fi
  scontrol update nodename="$HOST" state=resume 2>/dev/null || true
  sleep 1
done
sinfo

SLURM_ARGS=(--executor slurm --jobs 4 --slurm-status-command squeue --slurm-no-account
            --default-resources slurm_partition=test runtime=20 mem_mb=1000 --latency-wait 10)
"$PY" "$ROOT/tests/cluster/check_slurm.py" "$RUN" "${SLURM_ARGS[@]}"
echo "SLURM end-to-end: 3 passed, 0 failed"
# what .ci/run compares: commit this file with the change that was tested
bash "$ROOT/tests/cluster/inputs_hash.sh" > "$ROOT/tests/cluster/last_passed"
