#!/usr/bin/env bash
# 8 clients submitting at once to one mscd all get correct results: two
# collections, four clients each, every result equal to msc-run's.
. "$(dirname "$0")/mscd_lib.sh"

synth "$T/a" 3 1000 21
synth "$T/b" 3 1000 22
"$B/msc-run" --samples 30 -o "$T/ref_a.json" "$T"/a/*.ply || fail "msc-run a"
"$B/msc-run" --samples 30 -o "$T/ref_b.json" "$T"/b/*.ply || fail "msc-run b"
start_mscd data --workers 2

pids=()
for i in 0 1 2 3 4 5 6 7; do
    set=$([ $((i % 2)) -eq 0 ] && echo a || echo b)
    (
        j=$(client submit --samples 30 --name "client$i" --wait "$T/$set"/*.ply \
            2>"$T/c$i.err") || exit 1
        client fetch "$j" -o "$T/c$i.json" 2>>"$T/c$i.err" || exit 1
        same_maps "$T/c$i.json" "$T/ref_$set.json" 2>>"$T/c$i.err" || exit 1
        echo "$j" >"$T/c$i.job"
    ) &
    pids+=($!)
done
for i in 0 1 2 3 4 5 6 7; do
    wait "${pids[$i]}" || fail "client $i: $(cat "$T/c$i.err")"
done
ids=$(cat "$T"/c?.job | sort -u | wc -l)
[ "$ids" -eq 8 ] || fail "expected 8 distinct jobs, got $ids"
# each collection's meshes stored once, even when uploaded concurrently
[ "$(client stats | awk '$1 == "meshes" {print $2}')" -eq 6 ] || fail "meshes != 6"
pass "8 concurrent clients, 8 jobs, all equal to the in-process results"
stop_mscd
