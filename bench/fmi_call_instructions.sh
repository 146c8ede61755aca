#!/usr/bin/env bash
# Instructions per fmi2SetReal / fmi2GetReal call of the packed CvsaDamper, counted by callgrind
# (independent of the machine's load). Builds the fmi_overhead bench and runs its counting mode
# (FMI_CALLS=<kind>:<n>, see benches/fmi_overhead.rs) once per kind under callgrind, collecting
# only inside fmi2SetReal and fmi2GetReal; prints the instructions per call (or per set+get pair).
#   bench/fmi_call_instructions.sh [calls, default 20000]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-20000}
bin=$(cargo bench --bench fmi_overhead --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json,sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "fmi_overhead" and m.get("executable"):
        print(m["executable"])')
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '| call (CvsaDamper, %d calls) | instructions per call |\n|---|---:|\n' "$n"
for kind in set get get0 setget; do
    FMI_CALLS="$kind:$n" valgrind -q --tool=callgrind --callgrind-out-file="$out/$kind" \
        --toggle-collect='fmi2SetReal' --toggle-collect='fmi2GetReal' "$bin" >/dev/null
    total=$(sed -n 's/^summary: //p; s/^totals: //p' "$out/$kind" | head -1)
    case $kind in
        set) what="fmi2SetReal of 8 values" ;;
        get) what="fmi2GetReal of 8 values (outputs clean)" ;;
        get0) what="fmi2GetReal of 0 values (the fixed cost of an entry point)" ;;
        setget) what="fmi2SetReal + fmi2GetReal of 8 values (with the model's recalculation)" ;;
    esac
    # One fmi2GetReal of 8 values before the loop (the outputs made clean) is in every count.
    echo "| $what | $(python3 -c "print(round(($total) / $n))") |"
done
