#!/usr/bin/env bash
# docs/fmu.md: Tables III-V under OSP libcosim (Jacobi master, h = 0.001 s).
# Usage (from the repository root, in the project's venv): docs/measure/libcosim_tables.sh [OUT]
# Prints one "LIBCOSIM {...}" summary line per table into OUT/lcN.out.
set -euo pipefail
out=${1:-/tmp/pushrec-measure/libcosim}
mkdir -p "$out/ssp"
export PYTHONPATH=${PYTHONPATH:-$PWD}
python -m pushrec_cosim.cli fmu build --out "$out/fmus" > /dev/null
(cd "$out/ssp" && unzip -oq "$out/fmus/PushRecovery.ssp")
for t in 3 4 5; do
  python -c "import pushrec_cosim.study as s; print(s.load_study('studies/paper/table$t.toml').base_run().to_json())" > "$out/run$t.json"
  # pushrec_cosim.study first: a direct `-m pushrec_cosim.cosim.libcosim` hits a config <-> study
  # import cycle on this tree
  python -c "import sys, runpy, pushrec_cosim.study; sys.argv[0] = 'libcosim'; runpy.run_module('pushrec_cosim.cosim.libcosim', run_name='__main__')" \
    "$out/ssp" "$out/run$t.json" > "$out/lc$t.out" 2> "$out/lc$t.err" || true
  python -c "
import json, sys
line = [x for x in open('$out/lc$t.out') if x.startswith('LIBCOSIM ')][-1]
d = json.loads(line[len('LIBCOSIM '):])
print('Table $t:', 'recovered' if d['recovered'] else 'fell', d['fall_reason'] or '', 'stop', d['time_to_stop_s'], 'P', [round(x, 4) for x in d['P']])"
done
